// `mwarp edit`: one edit from files, written atomically with its report and page (cli.h).
#include "edit/edit.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli/cli.h"
#include "cli/common.h"
#include "cli/plot_page.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

struct Args {
  load::EditFiles files;
  std::string plot;  // --plot PAGE.html: the edit's page (plot/plot.h); empty = none
};

// Solves every constraint, warps the clip and writes the edited BVH (and the report, and the page)
// atomically. kOk when every constraint is met, kUnreachable when the output was written but some
// were not (with --strict: nothing is written, kUnreachable). Refuses (UsageError) an output path
// that names one of its inputs. Logs a one-line summary (info level).
ExitCode Run(const Args& args) {
  const auto start = std::chrono::steady_clock::now();
  const load::EditFiles& files = args.files;
  ValidateEditOptions(files.options);
  load::CheckEditPaths(files, {{"--plot", args.plot}});
  // The page needs every frame of both clips: the clip is decoded whole and the job keeps the
  // edited values.
  const bool plot = !args.plot.empty();
  // An error in another file (constraints, roles, limits) names the clip too, so that a message
  // of one of many edits run at once says which.
  const auto naming_clip = [&](const InputError& e) {
    return e.file() == files.clip ? e
                                  : InputError(e.file(), e.line(), e.column(),
                                               e.message() + " (clip " + files.clip + ")");
  };
  std::optional<load::LoadedEdit> loaded;
  edit::Outcome outcome;
  try {
    loaded.emplace(load::LoadEdit(files, /*hash_inputs=*/false, /*full_values=*/plot));
    outcome = edit::Run(loaded->request);
  } catch (const InputError& e) {
    throw naming_clip(e);
  }
  LogWarnings(outcome);

  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const std::string summary =
      fmt::format("{}: {}, {:.1f} ms", files.output, edit::Summary(outcome), ms);
  if (files.options.strict && outcome.exit != ExitCode::kOk) {
    for (const std::string& m : edit::UnmetMessages(outcome)) {
      spdlog::error("{}: error: {} (clip {})", files.constraints, m, files.clip);
    }
    spdlog::error("{} (--strict: nothing written)", summary);
    return outcome.exit;
  }
  std::vector<std::pair<std::string, std::string>> page;
  if (plot) page.emplace_back(args.plot, EditPage(files, outcome));
  load::CommitEdit(files, &outcome, std::move(page));
  spdlog::info("{}", summary);
  // Every unmet constraint named (unless -q), every constraint with -v.
  for (const std::string& m : edit::ConstraintMessages(outcome)) spdlog::debug("{}", m);
  for (const std::string& m : edit::UnmetMessages(outcome)) {
    spdlog::warn("{}: warning: {} (clip {})", files.constraints, m, files.clip);
  }
  return outcome.exit;
}

}  // namespace

void AddEdit(CLI::App& app, Commands* commands) {
  auto args = std::make_shared<Args>();
  load::EditFiles& f = args->files;
  CLI::App* cmd = app.add_subcommand(
      "edit", "Solve the constraints, warp the clip, write the edited BVH and a report");
  cmd->add_option("clip", f.clip, "BVH clip ('-' = standard input)")->required();
  cmd->add_option("constraints", f.constraints,
                  "Constraint file, JSON version 1 ('-' = standard input)")
      ->required();
  cmd->add_option("-o,--output", f.output, "Edited BVH ('-' = standard output)")->required();
  cmd->add_option("--report", f.report,
                  "Per-constraint and per-frame report: REPORT.json, or REPORT.csv for CSV");
  cmd->add_option("--roles", f.roles,
                  "Role overrides, applied after the constraint file's skeleton.roles");
  cmd->add_option("--limits", f.limits,
                  "Joint limits file (format of data/joint_limits.json; default: built in)");
  AddEditOptions(cmd, &f.options);
  cmd->add_option("--plot", args->plot,
                  "Also write the edit's page: one self-contained HTML file (as mwarp plot)");
  commands->push_back({cmd, [args] { return Run(*args); }});
}

}  // namespace mwarp::cli
