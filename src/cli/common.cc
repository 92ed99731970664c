// What the command files share (common.h).
#include "cli/common.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <map>

#include "core/error.h"
#include "core/names.h"
#include "load/load.h"

namespace mwarp::cli {

std::string Nearest(std::string_view word, const std::vector<std::string>& known) {
  auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
  // Optimal string alignment distance, rows of (|b| + 1).
  auto distance = [&](std::string_view a, std::string_view b) {
    const std::size_t n = b.size();
    std::vector<std::size_t> before(n + 1), last(n + 1), now(n + 1);
    for (std::size_t j = 0; j <= n; ++j) last[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      now[0] = i;
      for (std::size_t j = 1; j <= n; ++j) {
        const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
        now[j] = std::min({last[j] + 1, now[j - 1] + 1, last[j - 1] + cost});
        if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
            lower(a[i - 2]) == lower(b[j - 1])) {
          now[j] = std::min(now[j], before[j - 2] + 1);
        }
      }
      before.swap(last);
      last.swap(now);
    }
    return last[n];
  };
  const std::size_t bound = std::max<std::size_t>(2, word.size() / 3);
  std::string best;
  std::size_t best_distance = bound + 1;
  for (const std::string& k : known) {
    // Names far longer or shorter cannot be near; skip them before the quadratic work.
    const std::size_t gap =
        k.size() > word.size() ? k.size() - word.size() : word.size() - k.size();
    if (gap > bound) continue;
    const std::size_t d = distance(word, k);
    if (d < best_distance && d < word.size()) {
      best = k;
      best_distance = d;
    }
  }
  return best;
}

std::string DidYouMean(std::string_view word, const std::vector<std::string>& known) {
  const std::string near = Nearest(word, known);
  return near.empty() ? "" : " (did you mean '" + near + "'?)";
}

std::string UnknownOptionMessage(const CLI::App& app, const CLI::App* command, int argc,
                                 const char* const* argv) {
  std::vector<std::string> names;  // "--name" and "-n" of every option either takes
  for (const CLI::App* a : {&app, command}) {
    if (a == nullptr) continue;
    for (const CLI::Option* o : a->get_options()) {
      for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
      for (const std::string& n : o->get_snames()) names.push_back("-" + n);
    }
  }
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-' || arg == "-") continue;
    // A negative number is a value ("--offset -3,0,0"), not an option.
    if ((arg[1] >= '0' && arg[1] <= '9') || arg[1] == '.') continue;
    const std::string_view word = arg.substr(0, arg.find('='));
    if (std::find(names.begin(), names.end(), word) != names.end()) continue;
    // "-qv": short flags given together are left to CLI11.
    if (word.size() > 2 && word[1] != '-') continue;
    const std::string where = command == nullptr ? "mwarp" : "mwarp " + command->get_name();
    return where + ": unknown option '" + std::string(word) + "'" + DidYouMean(word, names);
  }
  return "";
}

void WriteStdout(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0) {
    throw IoError("-: error: cannot write to standard output");
  }
}

void LogClipWarnings(const bvh::Clip& clip) {
  for (const std::string& w : clip.warnings) spdlog::warn("{}: warning: {}", clip.source, w);
}

void LogWarnings(const edit::Outcome& o) {
  for (const std::string& w : o.warnings) spdlog::warn("{}", w);
}

figure::Spec FigureSpec(std::optional<skeleton::PositionMode> position_channels,
                        const figure::RoleOverrides& file_overrides, const std::string& file_source,
                        const std::string& roles_path) {
  figure::Spec spec;
  spec.position_channels = position_channels;
  spec.roles.push_back({file_overrides, file_source, "skeleton.roles"});
  if (!roles_path.empty()) spec.roles.push_back({load::ReadRoles(roles_path), roles_path, "roles"});
  return spec;
}

namespace {

// CLI11's IsMember over a name table.
template <class E, std::size_t N>
CLI::IsMember Member(const NameTable<E, N>& table) {
  std::vector<std::string> names;
  for (const Named<E>& n : table) names.emplace_back(n.name);
  return CLI::IsMember(names);
}

}  // namespace

void AddPositionChannels(CLI::App* cmd, std::optional<skeleton::PositionMode>* target) {
  cmd->add_option_function<std::string>(
         "--position-channels",
         [target](const std::string& v) { *target = ValueOf(skeleton::kPositionModes, v); },
         "Read position channels as added to OFFSET or replacing it, on every joint "
         "(default: detected per clip, and reported by info)")
      ->check(Member(skeleton::kPositionModes));
}

CLI::Validator NonNegativeInteger() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        std::size_t used = 0;
        long long v = -1;
        try {
          v = std::stoll(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != value.size() || v < 0 || v > 2147483647) {
          return "expected an integer from 0 to 2147483647, found " + value;
        }
        return "";
      },
      "INT>=0");
}

void AddConstraintChecks(CLI::App* cmd, edit::Options* o) {
  cmd->add_option_function<std::string>(
         "--out-of-range",
         [o](const std::string& v) { o->out_of_range = *ValueOf(constraints::kOutOfRanges, v); },
         "Keys past the clip's last frame: error (default: exit 3), skip (leave them out) or "
         "clamp (move them to the last frame); the report lists each")
      ->check(Member(constraints::kOutOfRanges));
  cmd->add_option_function<std::string>(
         "--far-targets", [o](const std::string& v) { o->far_targets_error = v == "error"; },
         fmt::format("A target more than {:g}x its chain's reach away (a file in the wrong unit?): "
                     "warn (default) or error (exit 3)",
                     edit::kFarFactor))
      ->check(CLI::IsMember({"warn", "error"}));
}

void AddEditOptions(CLI::App* cmd, edit::Options* o, bool solve_only) {
  if (!solve_only) {
    cmd->add_option("--k", o->k,
                    "Influence radius in frames for constraints that do not set their own k")
        ->check(NonNegativeInteger());
  }
  cmd->add_option_function<std::string>(
         "--swivel", [o](const std::string& v) { o->swivel = *ValueOf(ik::kSwivelModes, v); },
         "Elbow swivel: keep (default: the captured elbow), relative or table (the paper's "
         "Table 1 from the hand's roll), learned (the hand keeps its place on the forearm)")
      ->check(Member(ik::kSwivelModes));
  cmd->add_option("--soft-reach", o->soft_reach,
                  fmt::format("Approach full reach smoothly within this share of a limb's length, "
                              "0..{} (default 0: keys exact; the hand or foot stops up to 0.37 x "
                              "that short)",
                              edit::kMaxSoftReach));
  if (!solve_only) {
    cmd->add_flag("--strict", o->strict,
                  "Treat an unmet constraint as an error: exit 4 and write nothing");
    cmd->add_option_function<std::string>(
           "--numbers",
           [o](const std::string& v) { o->numbers = *ValueOf(edit::kNumberFormats, v); },
           "Changed numbers: input (default: with the decimals of their line, more at a key "
           "that needs them) or shortest (every digit of the exact value)")
        ->check(Member(edit::kNumberFormats));
    AddConstraintChecks(cmd, o);
  }
  AddPositionChannels(cmd, &o->position_channels);
}

std::string AsFlagMessage(const std::string& message) {
  const std::size_t colon = message.find(": ");
  if (colon == std::string::npos) return message;
  std::string flag = "--" + message.substr(0, colon);
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag + message.substr(colon);
}

void ValidateEditOptions(const edit::Options& options) {
  if (const std::string m = options.Validate(); !m.empty()) throw UsageError(AsFlagMessage(m));
}

}  // namespace mwarp::cli
