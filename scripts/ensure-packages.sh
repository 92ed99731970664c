#!/usr/bin/env bash
# Installs the named Debian packages that are not installed yet; does nothing when all are.
# Non-interactive and idempotent: runs `apt-get update` once, only when something is missing, and
# waits up to MWARP_APT_LOCK_TIMEOUT seconds (default 600) for another apt/dpkg to release its lock
# (on a shared machine another engineer's setup may be installing at the same moment).
# Usage: scripts/ensure-packages.sh PACKAGE...      e.g. scripts/ensure-packages.sh parallel
# Prints one line to stderr naming what it installs and how long that took; apt's own output goes to
# ${TMPDIR:-/tmp}/mwarp-apt.log and its tail is printed if apt fails.
set -euo pipefail
(($#)) || { echo "ensure-packages: usage: $0 PACKAGE..." >&2; exit 2; }
missing=()
for p in "$@"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
((${#missing[@]})) || exit 0

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
log=${TMPDIR:-/tmp}/mwarp-apt.log
lock=(-o "DPkg::Lock::Timeout=${MWARP_APT_LOCK_TIMEOUT:-600}")
echo "ensure-packages: installing ${missing[*]}" >&2
start=$SECONDS
if ! { $sudo apt-get "${lock[@]}" update -qq &&
       DEBIAN_FRONTEND=noninteractive $sudo apt-get "${lock[@]}" install -y -qq \
         --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
  echo "ensure-packages: apt-get failed installing ${missing[*]}; last lines of $log:" >&2
  tail -n 20 "$log" >&2
  exit 1
fi
echo "ensure-packages: installed ${missing[*]} in $((SECONDS - start)) s" >&2
