// Internal to src/cli: what the command files share. The option helpers declare the flags that
// several commands take, once; WriteStdout and the loggers are the commands' only output.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "edit/edit.h"
#include "figure/figure.h"
#include "skeleton/skeleton.h"

namespace mwarp::cli {

// Writes `text` to standard output; IoError if it cannot.
void WriteStdout(const std::string& text);
// Logs the clip's parse warnings as "<file>: warning: <message>".
void LogClipWarnings(const bvh::Clip& clip);
// Logs an edit's warnings (the clip's, as edit::Outcome::warnings has them).
void LogWarnings(const edit::Outcome& outcome);

// The figure spec of a command: the position-channel reading, then role overrides from a
// constraint file (`file_overrides`, JSON path "skeleton.roles" in `file_source`), then from
// `roles_path` (JSON path "roles", read here) when non-empty; built-in limits.
figure::Spec FigureSpec(std::optional<skeleton::PositionMode> position_channels,
                        const figure::RoleOverrides& file_overrides, const std::string& file_source,
                        const std::string& roles_path);

// --position-channels add|replace into `target` (nullopt = detected per clip).
void AddPositionChannels(CLI::App* cmd, std::optional<skeleton::PositionMode>* target);
// An integer from 0 to 2147483647, with a message that says so (CLI11's own range check prints
// DBL_MAX in full).
CLI::Validator NonNegativeInteger();

// The options of edit::Options that `mwarp edit`, `batch` and `solve` take, declared once with
// their help: --swivel and --soft-reach always; --k, --strict and --numbers unless `solve_only`
// (solve has k = 0 and prints JSON); --position-channels. Ranges are edit::Options::Validate's
// (ValidateEditOptions).
void AddEditOptions(CLI::App* cmd, edit::Options* options, bool solve_only = false);
// --out-of-range and --far-targets (edit::Options), for edit, batch and check.
void AddConstraintChecks(CLI::App* cmd, edit::Options* options);
// UsageError with edit::Options::Validate's message, the option named by its flag
// ("--soft-reach: expected a number from 0 to 0.5, found 0.7").
void ValidateEditOptions(const edit::Options& options);
// A Validate() message "key: ..." with the key written as the command line's flag "--key-name".
std::string AsFlagMessage(const std::string& message);

}  // namespace mwarp::cli
