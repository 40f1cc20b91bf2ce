#!/usr/bin/env bash
# A sweep as a Slurm job array on a real one-node cluster (docs/cluster.md, "Tested"); run by
# .ci/run, and runnable alone:
#   1. a 16-case IATR sweep submitted by `bladesail slurm --tasks 4 --submit`; the folder its
#      merge job writes is compared file by file with one process's;
#   2. the same with one array task killed mid-run (`scancel --signal=KILL`) and requeued: the
#      merged folder is still identical, the task resumed its part instead of starting over,
#      and every case is in the table once.
# Usage: scripts/test-slurm.sh [BINARY]   (default target/release/bladesail, built if missing).
# Where Slurm cannot be installed or started it says so and exits 0, or fails under CI=true.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/bladesail}
[ -x "$bin" ] || cargo build --release --quiet
bin=$(realpath "$bin")
work=$(mktemp -d -t bladesail-slurm.XXXXXX)
chmod go+rx "$work"
state=$work/cluster
cleanup() {
  scripts/slurm-cluster.sh stop "$state" || true
  if [ "${passed:-}" = yes ]; then rm -rf "$work"; else echo "test-slurm: left $work" >&2; fi
}
trap cleanup EXIT
fail() { echo "test-slurm: FAIL: $*" >&2; exit 1; }
skip() {
  [ "${CI:-}" = true ] && fail "$* (CI=true: the Slurm test must run)"
  echo "test-slurm: SKIP: $*"
  passed=yes
  exit 0
}

scripts/slurm-cluster.sh start "$state" >/dev/null || skip "no one-node Slurm cluster here"
# shellcheck disable=SC1091
. "$state/env"

# 16 one-blade IATR engagements and disengagements, about 1.5 s each on one core: each task's
# shard has 4 cases in two batches, so a kill after the first batch lands mid-run. The kept
# histories fall to shards 1 (the one killed) and 2: equal costs, disengagements ranked first.
cat >"$work/sweep.toml" <<EOF
name = "slurm-test"
base = "$(realpath sweeps/cases/iatr-engage.toml)"
[axes]
"environment.wind_kn" = [35, 60]
"environment.wod_deg" = [0, 90, 180, 270]
"manoeuvre.profile" = ["engage", "disengage"]
[output]
histories = ["c0003", "c0005"]
EOF
"$bin" sweep "$work/sweep.toml" --backend cpu --threads 2 --out "$work/single" >/dev/null

# The job ids `bladesail slurm --submit --json` printed.
submit() {
  "$bin" slurm "$work/sweep.toml" --tasks 4 --backend cpu --out "$1" --submit --json >"$1.json"
  array=$(sed -n 's/.*"array_job": "\([0-9]*\)".*/\1/p' "$1.json")
  merge=$(sed -n 's/.*"merge_job": "\([0-9]*\)".*/\1/p' "$1.json")
  [ -n "$array" ] && [ -n "$merge" ] || fail "no job ids from bladesail slurm: $(cat "$1.json")"
}

# Waits until none of the jobs $@ is queued or running (4 minutes at most).
wait_jobs() {
  local i
  for ((i = 0; i < 1200; i++)); do
    [ -z "$(squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null)" ] && return 0
    sleep 0.2
  done
  squeue >&2
  fail "jobs $* still queued after 4 minutes"
}

# The merged folder $1 holds the single process's files, byte for byte.
same_as_single() {
  local out=$1 f
  [ -s "$out/manifest.json" ] && grep -q '"shards_merged": 4' "$out/manifest.json" ||
    fail "$out was not merged: $(cat "$out/slurm/merge.out" 2>/dev/null)"
  diff <(cd "$work/single" && find . -type f ! -name manifest.json ! -name .bladesail.lock | sort) \
    <(cd "$out" && find . -path ./shards -prune -o -path ./slurm -prune -o -type f \
      ! -name manifest.json ! -name .bladesail.lock -print | sort) ||
    fail "$out has other files than one process writes"
  while read -r f; do
    cmp "$work/single/$f" "$out/$f" || fail "$out/$f differs from one process's"
  done < <(cd "$work/single" && find . -type f ! -name manifest.json ! -name .bladesail.lock)
  "$bin" status "$out" --json | grep -q '"done": 16' || fail "status of $out: not 16 cases done"
}

# 1. The array as submitted.
submit "$work/array"
wait_jobs "$array" "$merge"
same_as_single "$work/array"
echo "test-slurm: 4 array tasks and their merge job = one process, byte for byte"

# 2. Task 1 killed once its first batch is written, then requeued.
submit "$work/killed"
part=$work/killed/shards/shard-1-of-4/manifest.json
for ((i = 0; i < 1500; i++)); do
  if [ -s "$part" ] && grep -q '"cases_ok": [1-9]' "$part" && ! grep -q '"finished_utc": "' "$part"; then
    break
  fi
  sleep 0.1
done
grep -q '"finished_utc": "' "$part" 2>/dev/null && fail "task 1 finished before it could be killed"
scancel --signal=KILL "${array}_1"
for ((i = 0; i < 300; i++)); do
  squeue -h -j "${array}_1" -t RUNNING,COMPLETING 2>/dev/null | grep -q . || break
  sleep 0.1
done
"$bin" status "$work/killed" --json | tr -d ' \n' | grep -q '"shard":"1/4","state":"stopped"' ||
  fail "status does not show the killed shard stopped: $("$bin" status "$work/killed")"
done_before=$(sed -n 's/.*"cases_ok": \([0-9]*\).*/\1/p' "$part")
# The cancelled task leaves the merge's `afterok` on the array unsatisfiable: the script
# `bladesail slurm --submit` wrote requeues the task and mends the dependency.
"$work/killed/slurm/requeue.sh" 1
wait_jobs "$array" "$merge"
same_as_single "$work/killed"
resumed=$(sed -n 's/.*"cases_resumed": \([0-9]*\).*/\1/p' "$part")
[ "${resumed:-0}" -ge 1 ] || fail "the requeued task did not resume its part: $(cat "$part")"
echo "test-slurm: task 1 killed after $done_before of its cases, requeued, resumed $resumed; merge identical"
passed=yes
