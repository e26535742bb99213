#!/usr/bin/env bash
# Runs every benchmark binary built by `make bench` and prints its figures.
#   usage: scripts/run_benchmarks.sh WORKSPACE
set -eo pipefail
ws="${1:?usage: run_benchmarks.sh WORKSPACE}"
bin="$ws/devel/lib/radar_slam"
found=0
for b in "$bin"/bench_*; do
  [ -x "$b" ] || continue
  found=1
  echo "== $(basename "$b")"
  taskset -c 0 "$b" --benchmark_min_time=0.5 2>/dev/null || "$b"
done
# radar_slam_batch: 8 bags on 2 Dask workers against one after another (ratio)
echo "== bench_batch"
"$(dirname "${BASH_SOURCE[0]}")/bench_batch" --bin-dir "$bin"
[ $found -eq 1 ] || { echo "no benchmarks in $bin (run make bench)"; exit 1; }
