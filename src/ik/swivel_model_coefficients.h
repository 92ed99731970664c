// Internal to src/ik: the learned coefficients of swivel_model.cc (written by
// bench/quality/swivel_train; zero until trained).
#pragma once

#include "ik/swivel_model.h"

namespace mwarp::ik::internal {

inline constexpr SwivelReachTerms kSwivelReachCoefficients = {0, 0, 0, 0, 0, 0, 0, 0, 0};

}  // namespace mwarp::ik::internal
