// The per-run report of `mwarp edit` (and the record printed by `mwarp solve`): plain data plus
// its JSON and CSV forms. Never opens files.
//
// Units: positions and errors in the clip's file units, world frame; angles in degrees. Every
// number is written with the shortest decimal that round-trips (nlohmann::json's default), so the
// same run gives the same bytes. No wall-clock times are in the report (they would break
// byte-identical reruns); the one-line stderr summary carries them.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"

namespace mwarp::report {

// One constraint, as met by the written file (FK of the edited frame, not the solver's own claim).
struct ConstraintRecord {
  int index = 0;  // position in the constraint file's "constraints" array
  int frame = 0;  // 0-based
  int k = 0;      // influence radius used, frames (the constraint's own, else the default)
  // The frames the constraint may change: [frame - k, frame + k] within the clip (JSON "window":
  // [first, last]).
  int window_first = 0;
  int window_last = 0;
  std::string effector;          // "right_hand", "root", ...
  std::string joint;             // the effector's joint name ("" for root)
  Vec3 target = Vec3::Zero();    // world position asked for (offsets resolved), file units
  Vec3 achieved = Vec3::Zero();  // world position in the written file, file units
  double error = 0.0;            // |achieved - target|, file units
  std::optional<double> orientation_error_deg;  // angle between asked and written orientation
  // The solver's word: reached, reached_with_collar, reached_with_chest, limited, unreachable,
  // degenerate.
  std::string status;
  // Within tolerance by FK of the written values (edit.h: kPositionTolerance x chain length,
  // kOrientationToleranceDeg); what summary.met counts and --strict checks.
  bool met = false;
  // The position tolerance `error` was held to (file units; soft reach's allowance included), for
  // messages that say which quantity failed. Not written to the report.
  double position_tolerance = 0.0;
  std::vector<std::string> adjustments;  // "collar", "chest", "root" where the solver used them
  std::vector<std::string> clamped;      // joint names held at a joint limit
  std::optional<double> phi_deg;         // elbow swivel used (hands)
  std::optional<double> beta_deg;        // hand orientation angle used (hands)
  // What the written motion does that the constraint did not ask for, in words: an ignored
  // elbow position, an unconstrained planted foot that moved because the hips did, frames of its
  // window that needed a joint-limit correction.
  std::vector<std::string> warnings;
};

// One frame of the clip.
struct FrameRecord {
  int frame = 0;
  bool changed = false;                   // any channel value differs from the input
  int channels_changed = 0;               // how many
  double max_angle_change_deg = 0.0;      // largest |new - old| over the rotation channels
  Vec3 root_displacement = Vec3::Zero();  // new - old world position of the first root joint
  // Joint limits the warped frame broke and the edit held ("<joint> <angle>", limits.h names);
  // empty for almost every frame (the JSON form then leaves the key out).
  std::vector<std::string> limit_corrections;
  // Motion the edit could not keep within its bound on this frame, one sentence each with the
  // joint, its speed, the bound and the reason (edit.h "Speed"); empty for almost every frame
  // (the JSON form then leaves the key out; CSV: the "warnings" column of the frame's row).
  std::vector<std::string> warnings;
};

// The edited BVH a report belongs to; a reader checks that sha256sum of the file at `path` (taken
// relative to the report's folder) prints `sha256`.
struct OutputRecord {
  // The BVH's path relative to the report's folder when both are files, so the pair can move
  // together ("walk.bvh", "../clips/walk.bvh"); as given when the report goes to a descriptor
  // (standard output); "-" when the BVH went to standard output.
  std::string path;
  std::string sha256;  // SHA-256 of the BVH's bytes: 64 lowercase hex digits, as sha256sum prints
};

// The run's settings (JSON "options", in this order).
struct Options {
  std::string swivel = "keep";       // --swivel: keep, relative, table
  double soft_reach = 0.0;           // --soft-reach share of a limb; 0 = off
  std::string limits = "built-in";   // --limits FILE as given, or "built-in"
  std::optional<std::string> roles;  // --roles FILE as given (JSON null without)
  std::optional<int> k;              // --k N (JSON null without)
  bool strict = false;               // --strict
  // The position-channel reading (skeleton.h): "add" or "replace", root and other joints.
  std::string position_root = "add";
  std::string position_others = "add";
  std::string numbers = "input";  // --numbers: input, shortest
};

struct Report {
  std::string clip;         // the clip's path as given
  std::string constraints;  // the constraint file's path as given
  // The edited BVH (JSON: top-level "output" after "constraints_file"; CSV: the row "output"
  // with output_path and output_sha256). `mwarp edit` always sets it; unset, both forms leave it
  // out.
  std::optional<OutputRecord> output;
  Options options;
  std::vector<ConstraintRecord> constraint_records;
  std::vector<FrameRecord> frame_records;
  // Summary: every constraint is met (within tolerance in the written file), limited (unmet:
  // in reach, a joint held at a limit), or unreachable (unmet: out of reach, or a degenerate
  // chain).
  int met = 0;
  int limited = 0;
  int unreachable = 0;
  double worst_error = 0.0;  // max error over the constraints, file units
  int frames_changed = 0;
  int max_fit_levels = 0;          // most B-spline levels any channel needed
  bool fit_tolerance_met = true;   // every displacement point met within the fit tolerance
  double max_fit_residual = 0.0;   // worst |d - b(t)| at a constrained frame, degrees / file units
  int frames_limit_corrected = 0;  // frames with limit_corrections
  // Keys past the clip's end that --out-of-range skip or clamp left out or moved
  // (constraints::OutOfRange), file order. JSON: "out_of_range" after "constraints", only when
  // non-empty: [{"constraint": "constraints[3]", "effector", "frame" (asked), "time" (when given),
  // "action": "skipped" | "clamped", "to" (clamped: the frame used)}]; CSV: not written (a clamped
  // key's constraint row carries a warning).
  struct OutOfRangeRecord {
    std::string constraint;
    std::string effector;
    std::int64_t frame = 0;
    std::optional<double> time;
    bool skipped = true;
    int to = -1;
  };
  std::vector<OutOfRangeRecord> out_of_range;
};

nlohmann::ordered_json ConstraintToJson(const ConstraintRecord& r);
// The whole report as pretty JSON (2-space indent, trailing newline).
std::string ToJson(const Report& r);
// CSV, one table (a spreadsheet or pandas.read_csv loads it in one go): the header "record,
// constraint,frame,k,...,warnings,changed,...,limit_corrections,output_path,output_sha256", then a
// row per constraint (record "constraint"), a row per frame (record "frame": frame and the frame
// columns), and, when `output` is set, one row "output"; a row leaves the other records' columns
// empty. Lists are joined with ';'. LF line endings.
std::string ToCsv(const Report& r);

}  // namespace mwarp::report
