// Internal to src/ik: the learned coefficients of swivel_model.cc (written by
// bench/quality/swivel_train --write; fitted on the training subjects of
// bench/quality/capture_samples.h).
#pragma once

#include "ik/swivel_model.h"

namespace mwarp::ik::internal {

// Radians per term: p1, p2, p3, p1^2, p1 p2, p1 p3, p2^2, p2 p3, p3^2 (swivel_model.h).
inline constexpr SwivelReachTerms kSwivelReachCoefficients = {
    -1.7245633545646105e-01,  // p1
    +1.1999331357628812e-01,  // p2
    -4.5766191833270387e-01,  // p3
    -2.4589722762166941e-01,  // p1^2
    -1.7289455061576381e-01,  // p1 p2
    +2.3350502578356558e-01,  // p1 p3
    -1.4649887617030083e-01,  // p2^2
    +2.0652474312961333e-01,  // p2 p3
    -2.1488409250183321e-01,  // p3^2
};

}  // namespace mwarp::ik::internal
