// mwarp command line: CLI11 subcommands -> option structs -> cli::Run*() -> exit code.
//
// Errors: InputError prints its message once on standard error and exits 3, IoError exits 5,
// ResourceError and std::bad_alloc exit 7, a command-line error exits 2, anything else exits 1
// (see kExitCodes below and core/error.h). Help text that cannot be written (`--help >/dev/full`)
// exits 5.
//
// Adding a subcommand (solve, edit ...): write an Add<Name>(CLI::App&, std::vector<Command>*)
// function like AddInfo below that declares its options into a shared_ptr'd options struct and
// pushes {subcommand, [options] { return cli::Run<Name>(*options); }}, then call it in main.
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "constraints/constraints.h"
#include "core/error.h"
#include "core/version.h"
#include "io/io.h"

namespace {

using mwarp::ExitCode;

constexpr const char* kExitCodes =
    "Exit codes:\n"
    "  0  success\n"
    "  1  internal error (a bug in mwarp); mwarp diff: the clips differ\n"
    "  2  bad command line\n"
    "  3  bad input: a clip, constraint, roles or limits file is malformed or inconsistent\n"
    "  4  some constraints could not be met: output written anyway (with --strict: nothing "
    "written)\n"
    "  5  a file could not be read or written (nothing was written)\n"
    "  6  mwarp info: some of the 18 roles could not be mapped\n"
    "  7  resource exhausted: out of memory, the file size limit (ulimit -f), or an input\n"
    "     without a size (pipe, device) longer than 1 GiB (nothing was written)\n"
    "  8  mwarp batch: some jobs failed (their outputs not written; every other job's were)\n";

struct Command {
  CLI::App* app;
  std::function<ExitCode()> run;
};

// --position-channels add|replace, stored into `target` (nullopt = detect per clip).
void AddPositionChannelsOption(CLI::App* cmd,
                               std::optional<mwarp::skeleton::PositionMode>* target) {
  static const std::map<std::string, mwarp::skeleton::PositionMode> kModes = {
      {"add", mwarp::skeleton::PositionMode::kAdd},
      {"replace", mwarp::skeleton::PositionMode::kReplace}};
  cmd->add_option_function<std::string>(
         "--position-channels", [target](const std::string& v) { *target = kModes.at(v); },
         "Read position channels as added to OFFSET or replacing it, on every joint "
         "(default: detected per clip, and reported by info)")
      ->check(CLI::IsMember({"add", "replace"}));
}

// An integer >= 0, with a message that says so (CLI11's own range check prints DBL_MAX in full).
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

void AddInfo(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::InfoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "info", "Describe a clip: joints, channels, roles, limb lengths, height, up axis");
  cmd->add_option("clip", options->clip_path, "BVH clip ('-' = standard input)")->required();
  cmd->add_flag("--json", options->json, "Print one JSON object instead of text");
  cmd->add_option("--roles", options->roles_path,
                  "Role overrides, a JSON file {\"roles\": {\"right_wrist\": \"RightHand\"}}");
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunInfo(*options); }});
}

void AddContacts(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::ContactsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "contacts", "Foot and toe contacts of a clip (spans, planted poses) and its ground");
  cmd->add_option("clip", options->clip_path, "BVH clip ('-' = standard input)")->required();
  cmd->add_flag_callback(
      "--json", [options] { options->format = "json"; }, "Print JSON");
  cmd->add_flag_callback(
      "--csv", [options] { options->format = "csv"; }, "Print one CSV row per contact");
  cmd->add_option("--height-share", options->height_share,
                  "Height above the resting level, share of the figure's height (default 0.03)");
  cmd->add_option("--speed-share", options->speed_share,
                  "Speed, figure heights per second (default 0.5)");
  cmd->add_option("--min-duration", options->min_duration,
                  "Shortest contact, seconds (default 0.05)");
  cmd->add_option("--max-gap", options->max_gap,
                  "Longest gap joined into one contact, seconds (default 0.04)");
  cmd->add_option("--roles", options->roles_path, "Role overrides {\"roles\": {...}}");
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunContacts(*options); }});
}

void AddTerrain(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::TerrainOptions>();
  CLI::App* cmd = app.add_subcommand(
      "terrain", "Walk a clip over a terrain: planted feet on the new ground, hips following");
  cmd->add_option("clip", options->clip_path, "BVH clip ('-' = standard input)")->required();
  cmd->add_option("--terrain", options->terrain_path,
                  "Terrain JSON: a height map (PGM/PNG) or a slope, steps or box")
      ->required();
  cmd->add_option("-o,--output", options->output_path, "Edited BVH ('-' = standard output)")
      ->required();
  cmd->add_option("--report", options->report_path, "Per-contact report (JSON)");
  cmd->add_flag("--align-feet", options->align_feet,
                "Turn planted feet to the terrain's normal (default: as captured)");
  cmd->add_option("--roles", options->roles_path, "Role overrides {\"roles\": {...}}");
  cmd->add_option("--limits", options->limits_path, "Joint limits (data/joint_limits.json form)");
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunTerrain(*options); }});
}

void AddPose(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::PoseOptions>();
  CLI::App* cmd = app.add_subcommand(
      "pose", "World position and orientation of joints at frames (for authoring targets)");
  cmd->add_option("clip", options->clip_path, "BVH clip ('-' = standard input)")->required();
  cmd->add_option("--frame", options->frame, "Frame, 0-based (default 0)");
  cmd->add_option("--frames", options->frames, "Frames A:B, inclusive (a trajectory)");
  cmd->add_option("--time", options->time, "Time in seconds: the nearest frame");
  cmd->add_option("--joints", options->joints, "These joints only (names, comma-separated)")
      ->delimiter(',');
  cmd->add_flag("--effectors", options->effectors,
                "One row per effector (left_hand ... root) on its joint, instead of joints");
  cmd->add_flag_callback(
      "--json", [options] { options->format = "json"; }, "Print JSON");
  cmd->add_flag_callback(
      "--csv", [options] { options->format = "csv"; },
      "Print one CSV table (a row per frame and joint)");
  cmd->add_option("--roles", options->roles_path, "Role overrides (for --effectors)");
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunPose(*options); }});
}

void AddDiff(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::DiffOptions>();
  CLI::App* cmd = app.add_subcommand(
      "diff", "Compare two clips by structure and joint positions (exit 0 same, 1 different)");
  cmd->add_option("a", options->a_path, "First BVH clip")->required();
  cmd->add_option("b", options->b_path, "Second BVH clip")->required();
  cmd->add_option("--tolerance", options->tolerance,
                  "Largest joint distance that counts as the same, file units (default: 1e-9 x "
                  "the figure's height)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", options->json, "Print one JSON object");
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunDiff(*options); }});
}

void AddCheck(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::CheckOptions>();
  CLI::App* cmd =
      app.add_subcommand("check", "Validate a constraint file against a clip, without solving");
  cmd->add_option("clip", options->clip_path, "BVH clip")->required();
  cmd->add_option("constraints", options->constraints_path, "Constraint file (JSON, version 1)")
      ->required();
  cmd->add_option("--roles", options->roles_path,
                  "Role overrides, applied after the constraint file's skeleton.roles");
  cmd->add_option("--k", options->k, "Radius of constraints without their own k, as edit takes it")
      ->check(NonNegativeInteger());
  cmd->add_flag("--json", options->json,
                "Print the file as resolved on the clip (frames, file units), a file edit takes");
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunCheck(*options); }});
}

void AddEdit(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::EditOptions>();
  CLI::App* cmd = app.add_subcommand(
      "edit", "Solve the constraints, warp the clip, write the edited BVH and a report");
  cmd->add_option("clip", options->clip_path, "BVH clip ('-' = standard input)")->required();
  cmd->add_option("constraints", options->constraints_path,
                  "Constraint file, JSON version 1 ('-' = standard input)")
      ->required();
  cmd->add_option("-o,--output", options->output_path, "Edited BVH ('-' = standard output)")
      ->required();
  cmd->add_option("--report", options->report_path,
                  "Per-constraint and per-frame report: REPORT.json, or REPORT.csv for CSV");
  cmd->add_option("--roles", options->roles_path,
                  "Role overrides, applied after the constraint file's skeleton.roles");
  cmd->add_option("--limits", options->limits_path,
                  "Joint limits file (format of data/joint_limits.json; default: built in)");
  cmd->add_option("--k", options->k,
                  "Influence radius in frames for constraints that do not set their own k")
      ->check(NonNegativeInteger());
  cmd->add_option("--swivel", options->swivel,
                  "Elbow swivel: keep (default: the captured elbow), relative or table (the "
                  "paper's Table 1 from the hand's roll)")
      ->check(CLI::IsMember({"keep", "relative", "table"}));
  cmd->add_option("--soft-reach", options->soft_reach,
                  "Approach full reach smoothly within this share of a limb's length, 0..0.5 "
                  "(default 0: keys exact; the hand or foot stops up to 0.37 x that short)")
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_flag("--strict", options->strict,
                "Treat an unmet constraint as an error: exit 4 and write nothing");
  cmd->add_option("--numbers", options->numbers,
                  "Changed numbers: input (default: with the decimals of their line, more at a key "
                  "that needs them) or shortest (every digit of the exact value)")
      ->check(CLI::IsMember({"input", "shortest"}));
  cmd->add_option("--plot", options->plot_path,
                  "Also write the edit's page: one self-contained HTML file (as mwarp plot)");
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunEdit(*options); }});
}

void AddPlot(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "Draw an edit (trajectories, curves, poses, speeds) as one self-contained HTML page");
  cmd->add_option("original", options->original_path, "Original BVH clip ('-' = standard input)");
  cmd->add_option("edited", options->edited_path, "Edited BVH clip");
  cmd->add_option("--constraints", options->constraints_path,
                  "Constraint file of the edit: rows, windows, targets");
  cmd->add_option("--report", options->report_path,
                  "JSON report of the edit (mwarp edit --report): rows with their status");
  cmd->add_option("--roles", options->roles_path, "Role overrides file");
  cmd->add_option("--limits", options->limits_path, "Joint limits file (the limits drawn)");
  cmd->add_option("--batch", options->batch_path,
                  "A batch's results file: draw the overview page of the batch instead");
  cmd->add_option("--paths", options->paths,
                  "Also draw these effectors' trajectories, e.g. left_foot,right_foot")
      ->delimiter(',');
  cmd->add_option("-o,--output", options->output_path, "The page, HTML ('-' = standard output)")
      ->required();
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunPlot(*options); }});
}

void AddSolve(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::SolveOptions>();
  CLI::App* cmd = app.add_subcommand(
      "solve", "Solve one effector goal at one frame and print the result record as JSON");
  cmd->add_option("clip", options->clip_path, "BVH clip")->required();
  cmd->add_option("--frame", options->frame, "Frame, 0-based")
      ->required()
      ->check(NonNegativeInteger());
  cmd->add_option("--effector", options->effector,
                  "One of " + mwarp::constraints::EffectorNames([](const auto&) { return true; }))
      ->required();
  // Vectors: "X Y Z" or "X,Y,Z", as the help shows them.
  auto* position =
      cmd->add_option("--position", options->position, "World target X Y Z")->delimiter(',');
  auto* offset =
      cmd->add_option("--offset", options->offset, "Offset X Y Z from the current position")
          ->delimiter(',');
  position->excludes(offset);
  auto* quaternion = cmd->add_option("--quaternion", options->quaternion,
                                     "World orientation as a quaternion W X Y Z")
                         ->delimiter(',');
  auto* euler = cmd->add_option("--euler", options->euler_deg,
                                "World orientation as Euler angles A B C in degrees (--order)")
                    ->delimiter(',');
  quaternion->excludes(euler);
  cmd->add_option("--order", options->order, "Euler order of --euler (default ZXY)")->needs(euler);
  cmd->add_option("--elbow", options->elbow, "Elbow position X Y Z to swivel towards (hands)")
      ->delimiter(',');
  cmd->add_option("--swivel", options->swivel, "keep (default), relative or table")
      ->check(CLI::IsMember({"keep", "relative", "table"}));
  cmd->add_option("--soft-reach", options->soft_reach, "Soft reach, 0..0.5 (default 0)")
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_option("--roles", options->roles_path, "Role overrides file");
  cmd->add_option("--limits", options->limits_path, "Joint limits file");
  AddPositionChannelsOption(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunSolve(*options); }});
}

void AddBatch(CLI::App& app, std::vector<Command>* commands) {
  auto options = std::make_shared<mwarp::cli::BatchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Edit many clips: a manifest (JSON Lines or CSV) or a folder, in threads, resumable, "
      "shardable (exit 0 all met, 4 some unmet, 8 some jobs failed)");
  cmd->add_option("manifest", options->manifest,
                  "Jobs, one per line: JSON Lines {\"clip\", \"constraints\", \"output\", "
                  "\"report\", ...} or CSV (*.csv) with those columns; paths relative to its "
                  "folder");
  cmd->add_option("--clips", options->clips_dir, "Folder form: every *.bvh under DIR (recursing)");
  cmd->add_option("--constraints", options->constraints_path,
                  "Folder form: the constraint file for every clip");
  cmd->add_option("--out", options->out_dir, "Folder form: edited clips go to DIR/<same path>");
  cmd->add_option("--reports", options->reports_dir,
                  "Folder form: reports go to DIR/<same path>.report.json");
  cmd->add_option("--jobs", options->jobs, "Jobs run at once, in threads (default: the cores)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--shard", options->shard,
                  "Run only shard I of N (0-based, I/N): a job's shard is a hash of its key");
  cmd->add_option("--results", options->results_path,
                  "Results file, JSON Lines: one line per job (status, errors, hashes, time)");
  cmd->add_flag("--resume", options->resume,
                "Skip jobs the results file records as done whose inputs, options and outputs "
                "are unchanged");
  cmd->add_flag("--dry-run", options->dry_run, "List the jobs that would run (and skip); run none");
  cmd->add_option("--merge", options->merge,
                  "Merge the shards' results files into one summary (and --results FILE)")
      ->expected(1, -1);
  mwarp::batch::EditJob& d = options->defaults;
  cmd->add_option("--roles", d.roles_path, "Role overrides for every job (a job's \"roles\" wins)");
  cmd->add_option("--limits", d.limits_path, "Joint limits file for every job");
  cmd->add_option("--k", d.k, "Default influence radius, as mwarp edit --k")
      ->check(NonNegativeInteger());
  cmd->add_option("--swivel", d.swivel, "keep (default), relative or table, as mwarp edit")
      ->check(CLI::IsMember({"keep", "relative", "table"}));
  cmd->add_option("--soft-reach", d.soft_reach, "Soft reach, 0..0.5 (default 0), as mwarp edit")
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_flag("--strict", d.strict, "An unmet constraint fails its job (nothing written)");
  cmd->add_option("--numbers", d.numbers, "input (default) or shortest, as mwarp edit")
      ->check(CLI::IsMember({"input", "shortest"}));
  AddPositionChannelsOption(cmd, &d.position_channels);
  commands->push_back({cmd, [options] { return mwarp::cli::RunBatch(*options); }});
}

int RunGuarded(const std::function<ExitCode()>& run) {
  try {
    return static_cast<int>(run());
  } catch (const mwarp::InputError& e) {
    spdlog::error("{}", e.what());
    return static_cast<int>(ExitCode::kBadInput);
  } catch (const mwarp::UsageError& e) {
    spdlog::error("error: {}", e.what());
    return static_cast<int>(ExitCode::kUsage);
  } catch (const mwarp::IoError& e) {  // "path: error: reason", like InputError
    spdlog::error("{}", e.what());
    return static_cast<int>(ExitCode::kIo);
  } catch (const mwarp::ResourceError& e) {  // "path: error: reason"
    spdlog::error("{}", e.what());
    return static_cast<int>(ExitCode::kResource);
  } catch (const std::bad_alloc&) {
    spdlog::error("error: out of memory");
    return static_cast<int>(ExitCode::kResource);
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return static_cast<int>(ExitCode::kInternal);
  }
}

}  // namespace

int main(int argc, char** argv) {
  mwarp::io::InstallSignalHandlers();  // temporaries removed on a signal; SIGXFSZ ignored
  auto logger = spdlog::stderr_logger_mt("mwarp");  // thread-safe: edits may run in threads
  logger->set_pattern("%v");
  spdlog::set_default_logger(logger);

  CLI::App app{"mwarp: edit BVH motion with constraints (analytic IK + multilevel B-splines)",
               "mwarp"};
  app.footer(kExitCodes);
  app.set_version_flag("--version", "mwarp " + std::string(mwarp::kVersion));
  app.require_subcommand(1);
  app.fallthrough();  // -q / -v are accepted after the subcommand too
  bool quiet = false;
  bool verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print errors only");
  app.add_flag("-v,--verbose", verbose, "Print debugging detail");

  std::vector<Command> commands;
  AddInfo(app, &commands);
  AddPose(app, &commands);
  AddDiff(app, &commands);
  AddCheck(app, &commands);
  AddSolve(app, &commands);
  AddEdit(app, &commands);
  AddPlot(app, &commands);
  AddBatch(app, &commands);
  AddContacts(app, &commands);
  AddTerrain(app, &commands);

  // The first word that is not a flag names the command: an unknown one is named as such (CLI11
  // would only say that a subcommand is required).
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.starts_with('-')) continue;
    std::string known;
    bool found = false;
    for (const Command& c : commands) {
      found = found || c.app->get_name() == word;
      known += (known.empty() ? "" : ", ") + c.app->get_name();
    }
    if (!found) {
      spdlog::error("error: unknown command '{}'; the commands are {} (mwarp --help)", word, known);
      return static_cast<int>(ExitCode::kUsage);
    }
    break;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help, or the error with a hint
    std::cout.flush();
    if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout) {
      spdlog::error("error: cannot write to standard output: {}", std::strerror(errno));
      return static_cast<int>(ExitCode::kIo);
    }
    return rc == 0 ? 0 : static_cast<int>(ExitCode::kUsage);
  }
  spdlog::set_level(quiet     ? spdlog::level::err
                    : verbose ? spdlog::level::debug
                              : spdlog::level::info);

  for (const Command& c : commands) {
    if (c.app->parsed()) return RunGuarded(c.run);
  }
  return static_cast<int>(ExitCode::kUsage);  // unreachable: require_subcommand(1)
}
