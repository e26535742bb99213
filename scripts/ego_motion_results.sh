#!/usr/bin/env bash
# The Doppler ego-motion and the radar-fused odometry against ground truth on
# five simulated garage laps (the README's "Radar ego-motion" figures).
#
#   1. simulate_garage (cars 1, reflectors at radar height, 2.5 m/s, seed S;
#      SCENARIO instead, e.g. garage_cars1_moving with a car and a pedestrian)
#   2. candump_to_bag --ego-motion on its log, once per odometry variant:
#        wheel+gyro (today's EKF), radar+wheel+gyro, radar+gyro (instead of the
#        wheels), radar alone; each without and with the non-holonomic
#        constraint (no lateral velocity at base_link, as the simulator's vehicle)
#   3. evaluate_ego_motion on each bag: per-cycle ego-motion errors, those of
#      the temporal filter over the cycles (--ego-filter:
#      radar/ego_twist_filtered), the odometry's twist errors and ATE; a
#      Markdown table on stdout
#
#   usage: scripts/ego_motion_results.sh WORKSPACE [OUT_DIR] [SEED] [SCENARIO]
#          (default out/ego_motion, 1, garage_cars1_reflectors_low)
set -eo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
if [ "${1:-}" = "-h" ] || [ "${1:-}" = "--help" ] || [ -z "${1:-}" ]; then
  sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'
  [ -n "${1:-}" ] && exit 0 || exit 2
fi
ws="$1"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${2:-$here/out/ego_motion}"
seed="${3:-1}"
[ -f "$ws/devel/setup.bash" ] || { echo "ego_motion_results: $ws/devel/setup.bash: not a built workspace" >&2; exit 1; }
# shellcheck disable=SC1091
source "$ws/devel/setup.bash"
bin="$ws/devel/lib/radar_slam"
scenario="${4:-garage_cars1_reflectors_low}"
tag="seed$seed"
[ "$scenario" = garage_cars1_reflectors_low ] || tag="$scenario.seed$seed"
mkdir -p "$out"
sim="$out/sim_seed$seed/$scenario"
if [ ! -f "$sim.bag" ]; then
  "$bin/simulate_garage" --scenario "$scenario" --laps 5 --speed 2.5 --seed "$seed" --no-detections \
    --out "$out/sim_seed$seed" | tail -n 1
fi

rows=()
run() {  # name, candump_to_bag flags
  local name="$1"; shift
  local base
  base="$out/$tag.$(echo "$name" | tr -c 'a-z+\n' '_')"
  "$bin/candump_to_bag" --no-detections --ego-motion --ego-filter "$@" "$sim.candump" "$base.bag" > "$base.log"
  "$here/scripts/evaluate_ego_motion" --bag "$base.bag" --gt-bag "$sim.bag" --gt-tum "$sim.gt.tum" \
    --odometry-tum "$base.odometry.tum" --out "$base.json" > /dev/null
  rows+=("$(python3 - "$base.json" "$name" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); e = r["ego_motion"]; f = r["ego_motion_filtered"]; o = r["odometry"]
print("| %s | %.4f | %.4f | %.3f | %.4f / %.3f | %.4f | %.3f | %.3f | %.3f |" % (
    sys.argv[2], e["speed_rmse"], e["lateral_rmse"], e["yaw_rate_rmse_deg_s"], f["speed_rmse"],
    f["yaw_rate_rmse_deg_s"], o["speed_rmse"],
    o["yaw_rate_rmse_deg_s"], o["ate_raw_rmse"], o["ate_aligned_rmse"]))
PY
)")
  rm -f "$base.bag"
}
run "wheel+gyro"
run "radar+wheel+gyro" --fuse-radar-velocity
run "radar+gyro" --fuse-radar-velocity --no-wheel-speed
run "radar" --fuse-radar-velocity --no-wheel-speed --no-gyro
run "wheel+gyro, nh" --nonholonomic-x 0
run "radar+wheel+gyro, nh" --nonholonomic-x 0 --fuse-radar-velocity
run "radar+gyro, nh" --nonholonomic-x 0 --fuse-radar-velocity --no-wheel-speed
run "radar, nh" --nonholonomic-x 0 --fuse-radar-velocity --no-wheel-speed --no-gyro

echo
echo "five laps, seed $seed ($scenario, 2.5 m/s); nh = non-holonomic constraint at x = 0"
echo
echo "| odometry | ego speed RMSE [m/s] | ego lateral RMSE [m/s] | ego yaw-rate RMSE [°/s] | filtered ego speed [m/s] / yaw-rate [°/s] RMSE | odometry speed RMSE [m/s] | odometry yaw-rate RMSE [°/s] | ATE raw [m] | ATE aligned [m] |"
echo "|---|---|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
