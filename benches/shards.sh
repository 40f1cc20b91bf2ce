#!/usr/bin/env bash
# Shards against one process on the same sweep, on this machine (BENCHMARKS.md, "Shards and
# Slurm"): one `bladesail sweep` with --threads $CORES, then $CORES shards of one thread each at
# once and their merge, then (where scripts/slurm-cluster.sh can bring up a one-node cluster) the
# same as a Slurm array of $CORES one-CPU tasks with its merge job, from submit to merged; the
# ratios to the one process, each shard's own time, the merge's, and the time to load and check
# a sweep's cases (every shard pays it) for the 1 920-case grid.
# Usage: benches/shards.sh [SWEEP] [BINARY]   (defaults: sweeps/iatr-shol-quick.toml,
# target/release/bladesail). Writes under a temporary folder, removed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=${1:-sweeps/iatr-shol-quick.toml}
bin=$(realpath "${2:-target/release/bladesail}")
cores=$(nproc)
work=$(mktemp -d)
chmod go+rx "$work"
trap 'scripts/slurm-cluster.sh stop "$work/cluster" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
now() { date +%s.%N; }
since() { echo "$(now) - $1" | bc -l | xargs printf '%.2f'; }

t=$(now)
"$bin" sweep "$sweep" --backend cpu --threads "$cores" --out "$work/single" >/dev/null
single=$(since "$t")

t=$(now)
for ((k = 0; k < cores; k++)); do
  ( s=$(now); "$bin" sweep "$sweep" --backend cpu --threads 1 --shard "$k/$cores" \
      --out "$work/split" >/dev/null; echo "shard $k/$cores: $(since "$s") s" ) &
done
wait
shards=$(since "$t")
t=$(now)
"$bin" merge "$work/split" >/dev/null
merge=$(since "$t")
for f in cases.parquet summary.md; do
  cmp -s "$work/single/$f" "$work/split/$f" || { echo "$f differs" >&2; exit 1; }
done

t=$(now)
"$bin" slurm sweeps/iatr-actuation.toml --tasks 8 --out "$work/prepare" >/dev/null
prepare=$(since "$t")

slurm="no cluster (scripts/slurm-cluster.sh start failed)"
if scripts/slurm-cluster.sh start "$work/cluster" >/dev/null 2>&1; then
  # shellcheck disable=SC1091
  . "$work/cluster/env"
  t=$(now)
  "$bin" slurm "$sweep" --tasks "$cores" --cpus-per-task 1 --backend cpu --out "$work/array" \
    --submit --json >"$work/array.json"
  merge_job=$(sed -n 's/.*"merge_job": "\([0-9]*\)".*/\1/p' "$work/array.json")
  # The parts finished (every task's last batch written), then the merge job gone.
  for ((i = 0; ; i++)); do
    [ "$(cat "$work"/array/shards/*/manifest.json 2>/dev/null | grep -c '"finished_utc": "')" \
      -eq "$cores" ] && break
    [ -z "$(squeue -h 2>/dev/null)" ] && { echo "the array ended before every part finished" >&2; exit 1; }
    sleep 0.1
  done
  tasks=$(since "$t")
  while [ -n "$(squeue -h -j "$merge_job" 2>/dev/null)" ]; do sleep 0.1; done
  array=$(since "$t")
  slowest=$(sed -n 's/.*"wall_time_s": \([0-9.]*\).*/\1/p' "$work"/array/shards/*/manifest.json |
    sort -g | tail -1 | xargs printf '%.2f')
  cmp -s "$work/single/cases.parquet" "$work/array/cases.parquet" ||
    { echo "the array's cases.parquet differs" >&2; exit 1; }
  slurm="$array s (ratio $(echo "$array / $single" | bc -l | xargs printf '%.3f')): every task done at $tasks s, the slowest task's own run $slowest s"
fi

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $cores cores; $(date -u +%F)"
echo "sweep: $sweep"
echo "one process, $cores threads: $single s"
echo "$cores shards of 1 thread at once: $shards s (ratio $(echo "$shards / $single" | bc -l | xargs printf '%.3f'))"
echo "merge: $merge s"
echo "Slurm array of $cores one-CPU tasks, submit to merged: $slurm"
echo "load and check iatr-actuation.toml (1920 cases), as every shard does: $prepare s"
