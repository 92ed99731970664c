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
