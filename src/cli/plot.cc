// `mwarp plot` and the page of `mwarp edit --plot` (cli.h, RunPlot; plot/plot.h draws).
#include "plot/plot.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <optional>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/plot_page.h"
#include "constraints/constraints.h"
#include "io/io.h"

namespace mwarp::cli {

namespace {

// The page's common part: the skeleton and roles of the original clip, the rows, the values.
std::string Render(plot::Input input, const bvh::Clip& original, const skeleton::Skeleton& skel,
                   const roles::RoleMap& map) {
  input.clip = &original;
  input.skeleton = &skel;
  input.roles = &map;
  return plot::RenderHtml(input);
}

}  // namespace

std::string EditPage(const EditOptions& options, const edit::Request& request,
                     const edit::Outcome& outcome) {
  const bvh::Clip& clip = *request.clip;
  const skeleton::Skeleton skel(clip, skeleton::ChoosePolicy(clip, options.position_channels));
  const roles::RoleMap map = MapRoles(skel, request.constraints.role_overrides,
                                      options.constraints_path, options.roles_path);
  plot::Input input;
  input.original_name = options.clip_path;
  input.edited_name = options.output_path;
  input.constraints_name = options.constraints_path;
  input.report_name = options.report_path;
  input.original = clip.values;
  input.edited = outcome.values;
  if (request.limits) input.limits = *request.limits;
  input.keys = plot::KeysFromReport(outcome.record, skel, clip.num_frames, options.output_path);
  input.report = outcome.record;
  return Render(std::move(input), clip, skel, map);
}

ExitCode RunPlot(const PlotOptions& options) {
  if (!options.batch_path.empty()) {
    throw UsageError("mwarp plot --batch: not available yet");
  }
  if (options.original_path.empty() || options.edited_path.empty()) {
    throw UsageError("mwarp plot: give the original and the edited clip (or --batch FILE)");
  }
  if (options.original_path == "-" && options.edited_path == "-") {
    throw UsageError("the original and the edited clip cannot both come from standard input");
  }
  for (const std::string* in :
       {&options.original_path, &options.edited_path, &options.constraints_path,
        &options.report_path, &options.roles_path, &options.limits_path}) {
    if (!in->empty() && *in != "-" && options.output_path != "-" &&
        SamePath(options.output_path, *in)) {
      throw UsageError("-o would overwrite the input '" + *in + "' (" + options.output_path +
                       "); choose another output path");
    }
  }
  const bvh::Clip original = bvh::ReadFile(options.original_path);
  const bvh::Clip edited = bvh::ReadFile(options.edited_path);
  LogClipWarnings(original);
  LogClipWarnings(edited);
  const std::vector<std::string> structure = StructureDifferences(original, edited);
  if (!structure.empty()) {
    throw InputError(
        options.edited_path, 0, 0,
        fmt::format("not an edit of {}: {}{}", options.original_path, structure.front(),
                    structure.size() > 1
                        ? fmt::format(" (and {} more differences)", structure.size() - 1)
                        : ""));
  }
  const skeleton::Skeleton skel(original,
                                skeleton::ChoosePolicy(original, options.position_channels));
  std::optional<constraints::ConstraintSet> set;
  if (!options.constraints_path.empty()) set = constraints::ReadFile(options.constraints_path);
  const roles::RoleMap map = MapRoles(skel, set ? set->role_overrides : roles::RoleOverrides{},
                                      options.constraints_path, options.roles_path);

  plot::Input input;
  input.original_name = options.original_path;
  input.edited_name = options.edited_path;
  input.constraints_name = options.constraints_path;
  input.report_name = options.report_path;
  input.original = original.values;
  input.edited = edited.values;
  if (!options.limits_path.empty()) {
    input.limits =
        ik::ParseJointLimits(io::ReadWholeFile(options.limits_path), options.limits_path);
  }
  if (set) constraints::CheckAgainstClip(*set, original.num_frames, map, skel);
  if (!options.report_path.empty()) {
    input.report = plot::ParseReport(io::ReadWholeFile(options.report_path), options.report_path);
    input.keys =
        plot::KeysFromReport(*input.report, skel, original.num_frames, options.report_path);
  } else if (set) {
    input.keys = plot::KeysFromConstraints(*set, skel, map, original.num_frames, original.values,
                                           edited.values);
  }
  io::AtomicOutputs out;
  out.Add(options.output_path, Render(std::move(input), original, skel, map));
  out.Commit();
  return ExitCode::kOk;
}

}  // namespace mwarp::cli
