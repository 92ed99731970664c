// The mwarp commands, one function per subcommand. apps/mwarp/main.cc fills the option structs
// from the command line (CLI11) and calls Run*(); each returns the process exit code.
//
// Output: results go to standard output (text, or JSON with --json), deterministic and byte-stable
// for the same input. Warnings and errors go to spdlog's default logger (main configures it to
// write plain lines to standard error). Bad input is not reported here: the commands throw
// InputError / IoError and main prints the message once and maps it to an exit code
// (core/error.h ExitCode). This is the only part of src/ that logs.
#pragma once

#include <optional>
#include <string>

#include "bvh/bvh.h"
#include "core/error.h"
#include "roles/roles.h"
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
};

// `mwarp info`: joints and channels, role map, frame count and time, limb lengths, height, up axis
// guess and the position-channel policy. kOk, or kRolesIncomplete (after printing everything)
// naming every role that could not be mapped.
ExitCode RunInfo(const InfoOptions& options);

// `mwarp check`: parses clip and constraints, applies skeleton.roles then --roles, runs
// constraints::CheckAgainstClip and prints a one-line summary. kOk, or throws InputError
// (kBadInput).
ExitCode RunCheck(const CheckOptions& options);

// Shared by the commands (and by later ones such as solve/edit).
// The policy: forced when `forced` is set, otherwise detected.
skeleton::PositionPolicy ChoosePolicy(const bvh::Clip& clip,
                                      std::optional<skeleton::PositionMode> forced);
// Detected roles, then overrides from a constraint file (`file_overrides`, JSON path
// "skeleton.roles" in `file_source`), then from `roles_path` (JSON path "roles") when non-empty.
roles::RoleMap MapRoles(const skeleton::Skeleton& s, const roles::RoleOverrides& file_overrides,
                        const std::string& file_source, const std::string& roles_path);
// Logs the clip's parse warnings as "<file>: warning: <message>".
void LogClipWarnings(const bvh::Clip& clip);

}  // namespace mwarp::cli
