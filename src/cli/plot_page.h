// Internal to src/cli: the page `mwarp edit --plot` writes (plot.cc), from the edit's own request
// and outcome.
#pragma once

#include <string>

#include "cli/cli.h"
#include "edit/edit.h"

namespace mwarp::cli {

// The page of an edit that RunJob ran on a decoded clip with keep_values (the outcome's figure
// is the original clip's).
std::string EditPage(const EditOptions& options, const edit::Outcome& outcome);

}  // namespace mwarp::cli
