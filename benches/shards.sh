#!/usr/bin/env bash
# Shards against one process on the same sweep, on this machine (BENCHMARKS.md, "Shards and
# Slurm"): one `bladesail sweep` with --threads $CORES, then $CORES shards of one thread each at
# once and their merge; the ratio of the two wall times, each shard's own time, the merge's, and
# the time to load and check a sweep's cases (every shard pays it) for the 1 920-case grid.
# Usage: benches/shards.sh [SWEEP] [BINARY]   (defaults: sweeps/iatr-shol-quick.toml,
# target/release/bladesail). Writes under a temporary folder, removed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=${1:-sweeps/iatr-shol-quick.toml}
bin=$(realpath "${2:-target/release/bladesail}")
cores=$(nproc)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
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

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $cores cores; $(date -u +%F)"
echo "sweep: $sweep"
echo "one process, $cores threads: $single s"
echo "$cores shards of 1 thread at once: $shards s (ratio $(echo "$shards / $single" | bc -l | xargs printf '%.3f'))"
echo "merge: $merge s"
echo "load and check iatr-actuation.toml (1920 cases), as every shard does: $prepare s"
