#!/usr/bin/env bash
# make experiments: the measurements behind the README's results tables.
#
#   A. the timing defect and its fix: garage_cars1_reflectors_low, five laps at
#      1, 2.5, 5 and 8 m/s, seeds 1-3, SLAM with deskew on and off (+ the two
#      maps at 8 m/s, seed 1)
#   B. every scenario (six garage settings and the snowy parking lot), five laps
#      at 2.5 m/s: odometry alone, SLAM on the standard LaserScan, SLAM on DDAF
#
#   usage: scripts/run_experiments.sh WORKSPACE [OUT_DIR] [--quick]
#          (default OUT_DIR: out/experiments; --quick: A only, at 1 and 8 m/s, seed 1)
set -eo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ws="${1:?usage: run_experiments.sh WORKSPACE [OUT_DIR] [--quick]}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${2:-$here/out/experiments}"
quick="${3:-}"
# shellcheck disable=SC1091
source "$ws/devel/setup.bash"
bin="$ws/devel/lib/radar_slam"
t0=$(date +%s)
say() { echo "[experiments $(( $(date +%s) - t0 )) s] $*"; }
mkdir -p "$out"

run_slam() {  # sim_prefix run_dir [offline options...]
  local sim="$1" dir="$2"; shift 2
  mkdir -p "$dir"
  "$bin/radar_slam_offline" --bag "$sim.bag" --out "$dir" "$@" > "$dir/offline.txt"
  "$here/scripts/evaluate" --gt "$sim.gt.tum" --est "$dir/trajectory.tum" --map "$dir/map.yaml" \
    --floorplan "$sim.floorplan.yaml" --out "$dir/eval.json" > /dev/null
  "$here/scripts/evaluate" --gt "$sim.gt.tum" --est "$dir/odometry.tum" --out "$dir/eval_odom.json" > /dev/null
}

speeds="1 2.5 5 8"
seeds="1 2 3"
[ "$quick" = "--quick" ] && speeds="1 8" && seeds="1"
for v in $speeds; do
  for seed in $seeds; do
    d="$out/speed_${v}_seed_$seed"
    say "A: five laps at $v m/s, seed $seed"
    mkdir -p "$d/sim"
    "$bin/simulate_garage" --scenario garage_cars1_reflectors_low --laps 5 --speed "$v" --seed "$seed" --out "$d/sim" > /dev/null
    run_slam "$d/sim/garage_cars1_reflectors_low" "$d/deskew"
    run_slam "$d/sim/garage_cars1_reflectors_low" "$d/no_deskew" --no-deskew
    rm -f "$d/sim/"*.candump "$d/sim/"*.labels.csv "$d/sim/"*.bag  # keep GT and floor plan
  done
done

if [ "$quick" != "--quick" ]; then
  for s in $("$bin/simulate_garage" --list | awk '{print $1}'); do
    d="$out/scenario_$s"
    say "B: $s, five laps at 2.5 m/s"
    mkdir -p "$d/sim"
    "$bin/simulate_garage" --scenario "$s" --laps 5 --speed 2.5 --seed 1 --out "$d/sim" > /dev/null
    run_slam "$d/sim/$s" "$d/ddaf" --labels "$d/sim/$s.labels.csv"
    run_slam "$d/sim/$s" "$d/standard" --converter closest
    rm -f "$d/sim/"*.candump "$d/sim/"*.labels.csv "$d/sim/"*.bag
  done
fi

say "tables and figures"
"$here/scripts/experiment_tables" --dir "$out"
say "done: $out/results.md"
