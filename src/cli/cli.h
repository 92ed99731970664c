// The mwarp commands. One file per command (info.cc, pose.cc, diff.cc, check.cc, solve.cc,
// edit.cc, plot.cc, batch.cc, contacts.cc, terrain.cc) declares its CLI11 options beside its run
// function; Add<Name> puts the command on the app and its run function in `commands`.
// apps/mwarp/main.cc only assembles them, parses, and maps errors to exit codes.
//
// Output: results go to standard output (text, or JSON with --json), deterministic and byte-stable
// for the same input. Warnings and errors go to spdlog's default logger (main configures it to
// write plain lines to standard error). Bad input is not reported here: the commands throw
// InputError / UsageError / IoError / ResourceError and main prints the message once and maps it
// to an exit code (core/error.h ExitCode). This is the only part of src/ that logs.
//
// Files: each command turns its paths into a request through src/load (load.h), runs the job
// (edit::Run, terrain::Run, contacts::Run, plot::Run ...) and commits its outputs through load.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace mwarp::cli {

// A command on the app and what runs it once the command line is parsed (the exit code).
struct Command {
  CLI::App* app;
  std::function<ExitCode()> run;
};
using Commands = std::vector<Command>;

// `mwarp info`: joints and channels, role map, frame count and time, limb lengths, height, up axis
// guess and the position-channel policy. kOk, or kRolesIncomplete (after printing everything)
// naming every role that could not be mapped.
void AddInfo(CLI::App& app, Commands* commands);
// `mwarp pose`: the world position and orientation of every joint, the chosen joints or the
// effectors' joints at the chosen frames, by the FK the report uses.
void AddPose(CLI::App& app, Commands* commands);
// `mwarp diff`: two clips compared by structure, world joint and End Site positions, world joint
// orientations and optionally channel values (compare/compare.h); kOk when the same, kDifferent
// otherwise.
void AddDiff(CLI::App& app, Commands* commands);
// `mwarp check`: a constraint file resolved and checked against a clip, without solving.
void AddCheck(CLI::App& app, Commands* commands);
// `mwarp solve`: one goal at one frame (k = 0), printed as JSON.
void AddSolve(CLI::App& app, Commands* commands);
// `mwarp edit`: the edit, written atomically with its report (and page).
void AddEdit(CLI::App& app, Commands* commands);
// `mwarp plot`: the page of an edit, or the overview of a batch.
void AddPlot(CLI::App& app, Commands* commands);
// `mwarp batch`: many edits from a manifest or a folder (batch.h).
void AddBatch(CLI::App& app, Commands* commands);
// `mwarp contacts`: the foot (and toe) contacts of a clip and its ground.
void AddContacts(CLI::App& app, Commands* commands);
// `mwarp terrain`: the clip walked over a terrain (terrain/terrain.h).
void AddTerrain(CLI::App& app, Commands* commands);
// `mwarp retarget`: a clip put on another character's skeleton (retarget/retarget.h).
void AddRetarget(CLI::App& app, Commands* commands);

// "Did you mean": the name in `known` nearest to `word` by edit distance (insertions, deletions,
// substitutions and swaps of neighbours, each 1; letters compared without case), when that distance
// is at most max(2, |word| / 3) and below |word|; "" otherwise. Ties: the first in `known`.
std::string Nearest(std::string_view word, const std::vector<std::string>& known);
// " (did you mean 'X'?)" for X = Nearest(word, known), or "" when there is none.
std::string DidYouMean(std::string_view word, const std::vector<std::string>& known);
// The message for the first word of argv[1..argc) that looks like an option ("-x", "--name",
// "--name=value"; not a number) and that neither `command` (may be null) nor `app` takes:
// "mwarp diff: unknown option '--tolerence' (did you mean '--tolerance'?)"; "" when there is none.
std::string UnknownOptionMessage(const CLI::App& app, const CLI::App* command, int argc,
                                 const char* const* argv);

}  // namespace mwarp::cli
