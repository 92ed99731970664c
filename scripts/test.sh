#!/usr/bin/env bash
# Sets up and builds mwarp (scripts/setup.sh), then runs the whole test suite with CTest.
# The tests read real clips from ../shared/mocap (beside the checkout) and fail if it is missing.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
ctest --test-dir "${MWARP_BUILD_DIR:-build}" --output-on-failure -j "$(nproc)" --timeout 900
