// Internal to src/cli: the page `mwarp edit --plot` writes (plot.cc), from the edit's files and
// outcome.
#pragma once

#include <string>

#include "edit/edit.h"
#include "load/load.h"

namespace mwarp::cli {

// The page of an edit that edit::Run ran on a decoded clip with keep_values (the outcome's figure
// is the original clip's); the files name the inputs in the page's header.
std::string EditPage(const load::EditFiles& files, const edit::Outcome& outcome);

}  // namespace mwarp::cli
