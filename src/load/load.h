// The files of a job: the only room below the command line that opens input files. It reads
// clips, constraint files, roles and limits files and terrains, turns a job's paths into its
// request (EditFiles -> edit::Request, TerrainFiles -> terrain::Request), checks that no output
// names an input, hashes inputs, and commits a job's outputs atomically (io::AtomicOutputs).
// The rooms below it (edit, terrain, contacts, plot, ...) take parsed inputs and names, never a
// path to open (CTest headers.no_paths_below_load checks that they include no file I/O).
//
// Paths: as the user gave them; "-" is standard input (an input) or standard output (an
// output). Errors: the readers throw IoError / ResourceError (io.h) for a file that cannot be
// read and the parsers' InputError for bad content; path checks throw UsageError.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "ground/ground.h"
#include "plot/plot.h"
#include "retarget/retarget.h"
#include "terrain/terrain.h"

namespace mwarp::io {
class FolderSyncs;  // io/io.h
}  // namespace mwarp::io

namespace mwarp::load {

// ---- Inputs ----

// The bytes of a file ("-" = standard input); their SHA-256 (64 hex digits) into `sha256` when
// given.
std::string ReadBytes(const std::string& path, std::string* sha256 = nullptr);
// A BVH clip (bvh::Parse; the clip's source is `path`).
bvh::Clip ReadClip(const std::string& path, bvh::Decode decode = bvh::Decode::kAll,
                   std::string* sha256 = nullptr);
// A constraint file (constraints::Parse; its source is `path`).
constraints::ConstraintSet ReadConstraints(const std::string& path, std::string* sha256 = nullptr);
// A roles file {"roles": {"right_wrist": "RightHand", ...}} (figure::ParseRolesFile).
figure::RoleOverrides ReadRoles(const std::string& path, std::string* sha256 = nullptr);
// A joint limits file (data/joint_limits.json form; figure::ParseJointLimits).
figure::JointLimits ReadLimits(const std::string& path, std::string* sha256 = nullptr);
// A terrain file and the height map it names (ground::Parse, then the image, relative to the
// terrain file's folder, through ground::DecodeImage).
ground::Terrain ReadTerrain(const std::string& path);

// ---- Paths ----

// Two paths name one file: the same spelling, or the same identity (io::PathResolver: device and
// inode of the file, or of its deepest existing folder plus the names below; so symbolic links,
// symlinked folders and hard links are seen). "-" is standard input or output.
bool SamePath(const std::string& a, const std::string& b);

// A path with the flag (or manifest key) that gave it, for messages: {"-o", "out.bvh"}.
using FlaggedPath = std::pair<std::string, std::string>;

// UsageError when an output (each of `outputs`; empty paths ignored) names one of `inputs`
// (also through a symlink or another spelling: "-o would overwrite the input 'a.bvh' (x.bvh);
// choose another output path"), or two outputs name one place.
void CheckOutputs(const std::vector<std::string>& inputs, const std::vector<FlaggedPath>& outputs);

// ---- One edit ----

// One edit's files and options: what `mwarp edit` takes on its command line and a batch job in its
// manifest line (batch.h).
struct EditFiles {
  std::string clip;         // BVH clip, "-" = standard input. Required.
  std::string constraints;  // constraint JSON, "-" = standard input (not both). Required.
  std::string output;       // edited BVH, "-" = standard output. Required.
  std::string report;       // ".csv" (any case) gives CSV, anything else JSON; empty = none
  std::string roles;        // roles overrides, applied after the file's skeleton.roles
  std::string limits;       // joint limits (data/joint_limits.json format); empty = built-in
  edit::Options options;
  // The folder the relative paths above are taken from; empty = the current folder. The files
  // are opened there (At), but the report and the messages about their contents name them as
  // written above: `mwarp batch` gives a job the manifest's folder here and the manifest's own
  // spellings above, so that how the manifest's path is spelt ("m.jsonl", "$PWD/m.jsonl") changes
  // no byte of the report. `mwarp edit` leaves it empty.
  std::string base;
  // `path` (one of the above) as it is opened from the current folder: base/path when base is
  // set and path relative; "-" and empty paths as they are.
  std::string At(const std::string& path) const;
};

// SHA-256 (64 hex digits) of each input file's bytes; empty for a path not given.
struct InputHashes {
  std::string clip, constraints, roles, limits;
};
// A retarget's other inputs' SHA-256: its target clip and its map (RetargetFiles).
struct RetargetHashes {
  std::string to, map;
};

// A request with the inputs it views.
struct LoadedEdit {
  std::shared_ptr<const bvh::Clip> clip;  // the request's clip (the outcome's bvh views its bytes)
  edit::Request request;
  InputHashes inputs;  // filled when LoadEdit was asked to hash
};

// UsageError when an output (the BVH, the report, and each of `extra`, e.g. {"--plot", path})
// names an input or another output (CheckOutputs; the paths as opened, At), or when the clip and
// the constraints both come from standard input.
void CheckEditPaths(const EditFiles& files, const std::vector<FlaggedPath>& extra = {});
// Reads the files in the order `mwarp edit` always has (--roles, --limits, the constraints, then
// the clip) into a request; with `hash_inputs` their SHA-256 too. The clip is decoded whole with
// `full_values` (the edit then keeps every edited value, for a page of the edit), else lazily.
// Call CheckEditPaths first. Throws what the readers throw.
LoadedEdit LoadEdit(const EditFiles& files, bool hash_inputs, bool full_values = false);
// The --roles and --limits files of `files` into the request (`mwarp solve` and LoadEdit), their
// hashes into `hashes` when given.
void LoadOptionFiles(const EditFiles& files, edit::Request* request, InputHashes* hashes = nullptr);
// Whether CommitEdit writes anything for this outcome (not: strict and unmet).
bool HasOutputs(const EditFiles& files, const edit::Outcome& outcome);
// Commits the outcome's BVH and report (when files.report is set), with `extra` outputs ({path,
// bytes}), atomically, unless it holds nothing to write; the folders' fsync() left to
// `folder_syncs` when given (io::FolderSyncs: mwarp batch). Throws IoError / ResourceError /
// UsageError (io.h).
void CommitEdit(const EditFiles& files, edit::Outcome* outcome,
                std::vector<std::pair<std::string, std::string>> extra = {},
                io::FolderSyncs* folder_syncs = nullptr);

// ---- The terrain walk ----

struct TerrainFiles {
  std::string clip;     // BVH clip, "-" = standard input. Required.
  std::string terrain;  // terrain JSON (ground.h). Required.
  std::string output;   // edited BVH, "-" = standard output. Required.
  std::string report;   // JSON per contact (terrain.h); empty = none
  std::string roles, limits;
  terrain::Options options;
  std::optional<skeleton::PositionMode> position_channels;
};

struct LoadedTerrain {
  std::shared_ptr<const bvh::Clip> clip;
  terrain::Request request;
};

// UsageError when an output (the BVH, the report, each of `extra`: {"--plot", path}) names an
// input or another output.
void CheckTerrainPaths(const TerrainFiles& files, const std::vector<FlaggedPath>& extra = {});
// Reads the clip (decoded whole), the terrain and its map, the --roles and --limits files.
LoadedTerrain LoadTerrain(const TerrainFiles& files);
// Commits the walk's BVH and report, with `extra` outputs ({path, bytes}), atomically.
void CommitTerrain(const TerrainFiles& files, terrain::Outcome* outcome,
                   std::vector<std::pair<std::string, std::string>> extra = {});

// ---- Retargeting ----

// One retarget's files and options: what `mwarp retarget` takes on its command line. A batch job
// runs it as it runs an edit: fill these from the job's keys (the source from the clip, the target
// from "to", the map from "map", the outputs from the job's), CheckRetargetPaths,
// LoadRetarget, retarget::Run, CommitRetarget.
struct RetargetFiles {
  std::string source;     // the clip to retarget, "-" = standard input. Required.
  std::string target;     // any BVH of the target character (--to). Required.
  std::string output;     // the retargeted BVH, "-" = standard output. Required.
  std::string report;     // ".csv" (any case) gives CSV, anything else JSON; empty = none
  std::string map;        // --map: an earlier run's decisions (retarget::ParseMap); empty = decide
  std::string write_map;  // --write-map: where this run's decisions go; empty = nowhere
  std::string source_roles, target_roles;  // role overrides {"roles": {...}} per side
  std::string limits;                      // joint limits; empty = built-in
  retarget::Options options;
  std::optional<skeleton::PositionMode> position_channels;
  // The folder the relative paths above are taken from; empty = the current folder (as
  // EditFiles::base: a batch job gives the manifest's folder and its spellings, and the report and
  // messages name the files as spelt above).
  std::string base;
  std::string At(const std::string& path) const;  // as EditFiles::At
};

struct LoadedRetarget {
  std::shared_ptr<const bvh::Clip> source, target;  // the request's clips
  retarget::Request request;
  // With hash_inputs: the source as `clip`, the source roles as `roles`, the limits; the target
  // and the map in `retarget_inputs`.
  InputHashes inputs;
  RetargetHashes retarget_inputs;
};

// UsageError when an output (the BVH, the report, the map written) names an input (the clips, the
// map read, the roles and limits files) or another output, or when both clips come from standard
// input.
void CheckRetargetPaths(const RetargetFiles& files);
// Reads the roles, limits and map files, then the target and the source clip (decoded whole),
// into a request; with `hash_inputs` their SHA-256 too.
LoadedRetarget LoadRetarget(const RetargetFiles& files, bool hash_inputs = false);
// Commits the outcome's BVH, report and map (those asked for) atomically.
void CommitRetarget(const RetargetFiles& files, retarget::Outcome* outcome);

// ---- The page of an edit ----

struct PlotFiles {
  std::string original, edited;  // the two clips (same skeleton and frame count). Required.
  std::string constraints;       // rows, windows and targets; empty = none
  std::string report;            // rows with the edit's status (wins over constraints); JSON
  std::string roles, limits;     // applied after the constraint file's skeleton.roles; drawn
  // Effectors (constraints.h names) whose trajectories are also drawn.
  std::vector<std::string> paths;
  std::optional<skeleton::PositionMode> position_channels;
  // The folder the relative paths above are taken from ("" = the current folder); the page and
  // the messages name the files as written above (EditFiles::base: `plot --batch` gives each
  // job the folder its results line names its files from).
  std::string base;
  std::string At(const std::string& path) const;  // as EditFiles::At
};

// A page's inputs read from files: both clips, the original's figure, and the request that views
// them (so the object stays where it is made).
struct LoadedPlot {
  bvh::Clip original, edited;
  std::unique_ptr<const figure::Figure> figure;
  plot::Request request;
};

// UsageError when `output` names an input, or both clips come from standard input.
void CheckPlotPaths(const PlotFiles& files, const std::string& output);
// Reads the clips (decoded), the constraint file (resolved on the original clip and checked
// against it) or the report, the --roles and --limits files. InputError when the edited clip is
// not an edit of the original (bvh::StructureDifferences) or a file does not fit the clip;
// UsageError for an unknown effector in `paths`.
std::unique_ptr<const LoadedPlot> LoadPlot(const PlotFiles& files);

}  // namespace mwarp::load
