#!/usr/bin/env bash
# Runs every benchmark executable (bench_*) built by the radar_slam_benchmarks
# target and prints its figures.   usage: scripts/run_benchmarks.sh WORKSPACE
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ws="${1:?usage: run_benchmarks.sh WORKSPACE}"
found=0
for b in "$ws"/devel/lib/radar_slam/bench_*; do
  [ -x "$b" ] || continue
  found=1
  echo "== $(basename "$b")"
  "$b" --benchmark_counters_tabular=true
done
[ "$found" -eq 1 ] || { echo "run_benchmarks: no bench_* executables in $ws/devel/lib/radar_slam"; exit 1; }
