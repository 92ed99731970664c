// The mwarp commands, one function per subcommand. apps/mwarp/main.cc fills the option structs
// from the command line (CLI11) and calls Run*(); each returns the process exit code.
//
// Output: results go to standard output (text, or JSON with --json), deterministic and byte-stable
// for the same input. Warnings and errors go to spdlog's default logger (main configures it to
// write plain lines to standard error). Bad input is not reported here: the commands throw
// InputError / IoError and main prints the message once and maps it to an exit code
// (core/error.h ExitCode). This is the only part of src/ that logs.
//
// `edit` and `solve` read the files their options name (constraints, --roles, --limits), call
// edit::RunJob (edit.h) and commit its outcome atomically (io.h); the editing itself lives there.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "batch/batch.h"
#include "bvh/bvh.h"
#include "core/error.h"
#include "figure/figure.h"
#include "figure/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::cli {

struct InfoOptions {
  std::string clip_path;   // BVH file, "-" = standard input. Required.
  bool json = false;       // --json: one JSON object on standard output instead of text
  std::string roles_path;  // --roles FILE: {"roles": {...}} overrides; empty = none
  // --position-channels add|replace: forces the reading of position channels on every joint;
  // nullopt = detected per clip (skeleton::DetectPositionPolicy).
  std::optional<skeleton::PositionMode> position_channels;
};

struct CheckOptions {
  std::string clip_path;         // BVH file. Required.
  std::string constraints_path;  // constraint JSON (version 1). Required.
  std::string roles_path;        // --roles FILE, applied after the file's skeleton.roles
  std::optional<skeleton::PositionMode> position_channels;  // as InfoOptions
  std::optional<int> k;                                     // --k, as EditOptions
  bool json = false;  // --json: print the resolved constraint file instead
};

// `mwarp edit`'s options: one edit from files (batch.h, so a batch job is the same edit), and the
// page of the edit.
struct EditOptions : batch::EditJob {
  std::string plot_path;  // --plot PAGE.html: the edit's page (plot/plot.h); empty = none
};

struct PoseOptions {
  std::string clip_path;  // BVH clip, "-" = standard input. Required.
  // Which frames (at most one of the three; none = frame 0): --frame F, --frames A:B (inclusive),
  // --time T (seconds: the frame nearest T / frame time).
  std::optional<int> frame;
  std::optional<std::string> frames;
  std::optional<double> time;
  std::vector<std::string> joints;  // --joints A,B: these joints only (file names); empty = all
  bool effectors = false;           // --effectors: one row per mapped effector instead of joints
  std::string format = "text";      // --json, --csv: "json" | "csv" | "text"
  std::string roles_path;           // --roles FILE (for --effectors)
  std::optional<skeleton::PositionMode> position_channels;
};

struct DiffOptions {
  std::string a_path, b_path;       // the two clips. Required.
  std::optional<double> tolerance;  // --tolerance T (file units); default 1e-9 x figure height
  bool json = false;                // --json
  std::optional<skeleton::PositionMode> position_channels;  // as InfoOptions, for both clips
};

struct ContactsOptions {
  std::string clip_path;        // BVH clip, "-" = standard input. Required.
  std::string format = "text";  // --json, --csv: "json" | "csv" | "text"
  // --height-share, --speed-share, --min-duration, --max-gap (contacts.h Options; defaults there).
  std::optional<double> height_share, speed_share, min_duration, max_gap;
  std::string roles_path;                                   // --roles FILE
  std::optional<skeleton::PositionMode> position_channels;  // as InfoOptions
};

struct TerrainOptions {
  std::string clip_path;     // BVH clip, "-" = standard input. Required.
  std::string terrain_path;  // --terrain FILE: terrain JSON (terrain.h). Required.
  std::string output_path;   // -o: BVH, "-" = standard output. Required.
  std::string report_path;   // --report FILE: JSON per contact (terrain/terrain.h); empty = none
  bool align_feet = false;   // --align-feet: planted feet take the terrain's normal
  std::string roles_path;    // --roles FILE
  std::string limits_path;   // --limits FILE
  std::optional<skeleton::PositionMode> position_channels;  // as InfoOptions
};

struct PlotOptions {
  std::string original_path, edited_path;  // the two clips (same skeleton and frame count)
  std::string constraints_path;            // --constraints: rows, windows and targets; empty = none
  std::string report_path;  // --report: rows with the edit's status (wins over --constraints)
  std::string roles_path;   // --roles FILE, applied after the constraint file's skeleton.roles
  std::string limits_path;  // --limits FILE: the limits drawn; empty = built-in
  std::string batch_path;   // --batch results.jsonl: the batch overview instead of one edit
  std::string output_path;  // -o: the page, "-" = standard output. Required.
  // --paths left_foot,right_foot: also draw these effectors' trajectories (effector names of
  // constraints.h), e.g. for `mwarp terrain`'s edits, which have no constraint file.
  std::vector<std::string> paths;
  std::optional<skeleton::PositionMode> position_channels;  // as InfoOptions, for both clips
};

struct SolveOptions {
  std::string clip_path;                          // BVH clip. Required.
  int frame = 0;                                  // --frame F, 0-based
  std::string effector;                           // --effector left_hand|right_hand|root|...
  std::optional<std::array<double, 3>> position;  // --position X Y Z (world, file units)
  std::optional<std::array<double, 3>> offset;    // --offset X Y Z (added to the current position)
  std::optional<std::array<double, 4>> quaternion;  // --quaternion W X Y Z (world orientation)
  std::optional<std::array<double, 3>> euler_deg;   // --euler A B C with --order (default ZXY)
  std::string order = "ZXY";
  std::optional<std::array<double, 3>> elbow;  // --elbow X Y Z (world)
  std::string swivel = "keep";
  double soft_reach = 0.0;
  std::string roles_path;
  std::string limits_path;
  std::optional<skeleton::PositionMode> position_channels;
};

struct BatchOptions {
  // The jobs: a manifest (JSON Lines, or CSV when it ends ".csv"; batch.h), or the folder form
  // --clips DIR --constraints FILE --out DIR [--reports DIR]; exactly one of the two.
  std::string manifest;
  std::string clips_dir, constraints_path, out_dir, reports_dir;
  batch::EditJob defaults;         // --k, --swivel, --soft-reach, --strict, --roles, --limits, ...
  std::optional<int> jobs;         // --jobs N; default: the cores
  std::string shard;               // --shard I/N; empty = the whole batch
  std::string results_path;        // --results FILE
  bool resume = false;             // --resume
  bool dry_run = false;            // --dry-run: list what would run on standard output, run nothing
  std::vector<std::string> merge;  // --merge FILES: merge shards' results instead of running
};

// `mwarp batch`: runs the jobs (batch.h), prints one summary line on standard error (and a
// progress bar when it is a terminal and -q is not given), writes the results file. 0 / 4 / 8
// (batch::BatchExit); with --merge, the merged batch's. Errors of the batch itself throw as the
// other commands do.
ExitCode RunBatch(const BatchOptions& options);

// `mwarp edit`: solves every constraint, warps the clip and writes the edited BVH (and the report)
// atomically. kOk when every constraint is met, kUnreachable when the output was written but some
// were not (with --strict: nothing is written, kUnreachable). Refuses (InputError) an output
// path that names one of its inputs. Logs a one-line summary (info level).
ExitCode RunEdit(const EditOptions& options);

// `mwarp solve`: one constraint at one frame (k = 0), printed as JSON on standard output: the
// report's constraint record and the new values of every channel that changed. kOk when met,
// kUnreachable otherwise.
ExitCode RunSolve(const SolveOptions& options);

// `mwarp info`: joints and channels, role map, frame count and time, limb lengths, height, up axis
// guess and the position-channel policy. kOk, or kRolesIncomplete (after printing everything)
// naming every role that could not be mapped.
ExitCode RunInfo(const InfoOptions& options);

// `mwarp check`: parses clip and constraints, applies skeleton.roles then --roles, resolves the
// file on the clip as edit does (times, k_seconds, height units; then --k), runs
// constraints::CheckAgainstClip and prints a summary line, the scale it resolved with and one line
// per constraint as resolved (frame, k, target in file units); with --json the resolved file
// (constraints::ToJson) instead. kOk, or throws InputError (kBadInput).
ExitCode RunCheck(const CheckOptions& options);

// `mwarp pose`: the world position and orientation (quaternion w x y z, and Euler angles in the
// joint's own channel order, degrees) of every joint, the chosen joints or the effectors' joints at
// the chosen frames, by the FK the report uses (skeleton.h), in file units. Text, JSON or one CSV
// table on standard output. kOk; a frame outside the clip or an unknown joint is a UsageError.
ExitCode RunPose(const PoseOptions& options);

// `mwarp contacts`: the foot (and toe) contacts of a clip and its ground (contacts.h), as text,
// JSON or CSV on standard output. kOk; unmapped ankles or bad thresholds: InputError.
ExitCode RunContacts(const ContactsOptions& options);

// `mwarp terrain`: walks the clip over a terrain (terrain/terrain.h): feet planted on the new
// ground at every contact, hips following, swing feet clearing it, the upper body as captured;
// writes the BVH (and the report) atomically. A terrain at the clip's own ground writes the input
// unchanged. kOk, or kUnreachable when some key was not met (output written anyway). Refuses
// outputs that name an input (UsageError).
ExitCode RunTerrain(const TerrainOptions& options);

// `mwarp diff`: compares two clips by structure (joints, parents, channels, frame count and time)
// and by the world position of every joint on every frame, both read with A's position-channel
// policy. Prints the frames that differ most (joint, distance in file units and as a share of
// the figure's height). kOk when the structure is the same and no joint is farther apart than
// the tolerance on any frame, kDifferent (1) otherwise.
ExitCode RunDiff(const DiffOptions& options);

// `mwarp plot`: the page of one edit (plot/plot.h) from the original and the edited clip, with the
// rows of --report or --constraints, written atomically to -o. Refuses (UsageError) an output that
// names an input; InputError when the clips' structures differ or a report or constraint file does
// not fit the clip. With --batch (no clips): the overview of a batch's results file (the JSON
// Lines of `mwarp batch --results`, src/batch/batch.h) at -o, and each drawable job's page in
// <-o's stem>_jobs/ beside it, all in one atomic commit; a job whose files cannot be drawn is
// listed with the reason (a warning), not drawn. kOk.
ExitCode RunPlot(const PlotOptions& options);

// Shared by the commands.
// Two paths name one file (batch.h).
using batch::SamePath;
// Differences of structure between two clips (joints, parents, channels, frame count and time),
// in words; empty when the two can be compared frame by frame.
std::vector<std::string> StructureDifferences(const bvh::Clip& a, const bvh::Clip& b);
// Writes `text` to standard output; IoError if it cannot.
void WriteStdout(const std::string& text);
// The figure spec of a command: the position-channel reading, then role overrides from a
// constraint file (`file_overrides`, JSON path "skeleton.roles" in `file_source`), then from
// `roles_path` (JSON path "roles", read here) when non-empty; built-in limits.
figure::Spec FigureSpec(std::optional<skeleton::PositionMode> position_channels,
                        const figure::RoleOverrides& file_overrides, const std::string& file_source,
                        const std::string& roles_path);
// Logs the clip's parse warnings as "<file>: warning: <message>".
void LogClipWarnings(const bvh::Clip& clip);

}  // namespace mwarp::cli
