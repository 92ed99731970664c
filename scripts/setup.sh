#!/usr/bin/env bash
# Installs what mwarp needs (Debian 12 packages) and builds it in build/ (Release).
# Idempotent: installs only missing packages, and a second build only rebuilds what changed.
# Usage: scripts/setup.sh            (sourced by demo.sh and test.sh; also fine on its own)
# Environment: MWARP_BUILD_DIR (default build), MWARP_CMAKE_ARGS (extra configure arguments),
# MWARP_INFRA_TESTS (1: also the packages of tests/infra: Slurm, munge, GNU parallel, Chromium),
# MWARP_BUILD_TARGETS (only these targets; default all), MWARP_BUILD_JOBS (default: the cores).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

packages=(build-essential cmake ninja-build libeigen3-dev nlohmann-json3-dev libcli11-dev
          libspdlog-dev libfmt-dev libgtest-dev libbenchmark-dev zlib1g-dev libssl-dev
          libpng-dev
          python3
          clang libclang-rt-14-dev)  # clang + libFuzzer for scripts/fuzz.sh
if [[ ${MWARP_INFRA_TESTS:-0} == 1 ]]; then  # tests/infra/run.sh (each self-test also checks its own)
  packages+=(slurm-wlm munge parallel chromium python3 fonts-dejavu-core)
fi
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build_dir=${MWARP_BUILD_DIR:-build}
# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release ${MWARP_CMAKE_ARGS:-} >/dev/null
# MWARP_BUILD_TARGETS (e.g. "mwarp"): build only these targets (the demo needs the binary alone).
# shellcheck disable=SC2086
cmake --build "$build_dir" -j "${MWARP_BUILD_JOBS:-$(nproc)}" ${MWARP_BUILD_TARGETS:+--target $MWARP_BUILD_TARGETS}
