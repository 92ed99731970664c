# shellcheck shell=bash
# Helpers shared by the tests/infra self-tests (sourced, not run).
# Each self-test prints "NAME: ok - CHECK" / "NAME: FAIL - CHECK" lines, and at the end one summary
# line with its total time; it exits 1 if any check failed.

infra_name=${infra_name:-infra}
infra_failed=0
infra_checks=0

ok() { infra_checks=$((infra_checks + 1)); echo "$infra_name: ok - $*"; }
not_ok() {
  infra_checks=$((infra_checks + 1))
  infra_failed=$((infra_failed + 1))
  echo "$infra_name: FAIL - $*"
}
check() {  # check DESCRIPTION COMMAND...   runs COMMAND; ok if it exits 0
  local what=$1
  shift
  if "$@"; then ok "$what"; else not_ok "$what"; fi
}

# shards_ok DIR N ARGS: DIR holds shard-I-of-N.txt and results-I.jsonl for every I in [0, N), each
# written by tests/infra/standin-mwarp.sh for shard I of N with extra arguments ARGS, and nothing for
# any other shard. Prints what is wrong.
shards_ok() {
  local dir=$1 n=$2 args=$3 i f good=1
  for ((i = 0; i < n; i++)); do
    f=$dir/shard-$i-of-$n.txt
    if [[ ! -f $f ]]; then
      echo "  missing $f"
      good=0
      continue
    fi
    grep -qx "task=$i" "$f" || { echo "  $f: wrong task id: $(grep ^task= "$f")"; good=0; }
    grep -qx "count=$n" "$f" || { echo "  $f: wrong count: $(grep ^count= "$f")"; good=0; }
    grep -qx 'host=..*' "$f" || { echo "  $f: no host name"; good=0; }
    grep -qxF "args=$args" "$f" || { echo "  $f: extra arguments $(grep ^args= "$f"), want '$args'"; good=0; }
    [[ -s $dir/results-$i.jsonl ]] || { echo "  missing $dir/results-$i.jsonl"; good=0; }
  done
  local count
  count=$(find "$dir" -maxdepth 1 -name 'shard-*-of-*.txt' | wc -l)
  ((count == n)) || { echo "  $count shard files in $dir, want $n"; good=0; }
  ((good))
}

# Seconds with one decimal since the epoch-relative time $1 (from now_s).
now_s() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

# The real mwarp binary for the batch self-tests: $MWARP_BIN, else the build of scripts/test.sh.
mwarp_binary() { echo "${MWARP_BIN:-$root/${MWARP_BUILD_DIR:-build}/apps/mwarp/mwarp}"; }

# batch_reference MWARP WORK: the batch library of tests/batch/make_library.py (the shared human
# clips x 3 constraint sets, 75 jobs) in WORK/lib, and the single-process batch of it in
# WORK/single (manifest copied there: outputs under WORK/single/out, results.jsonl, its exit code
# in WORK/single/rc). Inputs are absolute paths in the manifest, so a copy of it anywhere else
# must give the same bytes.
batch_reference() {
  local mwarp=$1 work=$2
  python3 "$root/tests/batch/make_library.py" "$mwarp" "$root/../shared/mocap" "$work/lib" >/dev/null ||
    return 1
  mkdir -p "$work/single" && cp "$work/lib/manifest.jsonl" "$work/single/"
  local rc=0
  "$mwarp" batch "$work/single/manifest.jsonl" --jobs 2 --results "$work/single/results.jsonl" -q || rc=$?
  echo "$rc" >"$work/single/rc"
  ((rc == 0 || rc == 4))
}

# batch_same_as_reference WORK DIR MERGED: DIR/out holds exactly the bytes of WORK/single/out and
# no temporary file; the merged results MERGED list the same jobs in the same order, with the same
# exit codes and output hashes, as WORK/single/results.jsonl. Prints what is wrong.
batch_same_as_reference() {
  local work=$1 dir=$2 merged=$3
  if ! diff -r "$work/single/out" "$dir/out" >/dev/null; then
    diff -rq "$work/single/out" "$dir/out" | head -5
    return 1
  fi
  local left
  left=$(find "$dir" -name '.*.mwarp-*')
  [[ -z $left ]] || { echo "  temporary files left: $left"; return 1; }
  python3 - "$merged" "$work/single/results.jsonl" <<'PY'
import json, sys
got = [json.loads(l) for l in open(sys.argv[1])]
ref = [json.loads(l) for l in open(sys.argv[2])]
if [g["key"] for g in got] != [r["key"] for r in ref]:
    sys.exit("  merged results list other jobs than the single-process batch")
for g, r in zip(got, ref):
    for k in ("index", "exit", "met", "unmet", "output_sha256", "report_sha256", "inputs"):
        if g[k] != r[k]:
            sys.exit(f"  {g['key']}: {k} is {g[k]}, the single-process batch has {r[k]}")
PY
}

# check_cluster_gone PIDS: after `cluster.sh stop`, no daemon listed in PIDS (a copy of the
# cluster's pids file taken after start: name pid start-time) and no other process of the
# cluster (MWARP_SLURM_DAEMON_OF in its environment, e.g. a slurmstepd) is still running.
check_cluster_gone() {
  local still="" name pid st stat rest f strays
  while read -r name pid st; do
    stat=$(cat "/proc/$pid/stat" 2>/dev/null || true)
    rest=${stat##*) }
    read -ra f <<<"$rest"
    # A zombie (Z) has exited: the container's pid 1 may not reap orphans.
    if [[ -n $stat && ${f[0]} != Z && ${f[19]} == "$st" ]]; then still+=" $name($pid)"; fi
  done <"$1"
  check "no daemon it started is still running${still:+:$still}" test -z "$still"
  strays=$(grep -lzxF "MWARP_SLURM_DAEMON_OF=$MWARP_SLURM_DIR" /proc/[0-9]*/environ 2>/dev/null |
           while read -r e; do p=${e#/proc/}; p=${p%/environ}
             [[ $(awk '{print $3}' "/proc/$p/stat" 2>/dev/null) == Z ]] || echo "$p"; done || true)
  check "no process of the cluster left${strays:+: $strays}" test -z "$strays"
}
