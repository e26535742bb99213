#!/usr/bin/env bash
# The Radish figures of the README: both real laser logs (test/data/radish/)
# at three odometry noise levels, through radar_slam_offline with the shipped
# configuration, measured by relation_error against the corrected poses.
#
#   usage: scripts/run_radish.sh WORKSPACE [OUT_DIR] [SEED] [-- offline options...]
#          (default OUT_DIR: out/radish, SEED 1)
#
#   noise levels (carmen_to_bag): low  0.05 deg/sqrt(m) yaw, 1 % scale
#                                 mid  0.3  deg/sqrt(m) yaw, 2 % scale
#                                 high 1.0  deg/sqrt(m) yaw, 3 % scale
# Writes OUT_DIR/LOG_LEVEL/{bag,summary.json,relations.json,...} and OUT_DIR/results.md.
set -eo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ws="${1:?usage: run_radish.sh WORKSPACE [OUT_DIR] [SEED] [-- offline options...]}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${2:-$here/out/radish}"
seed="${3:-1}"
shift $(( $# < 3 ? $# : 3 ))
[ "${1:-}" = "--" ] && shift
# shellcheck disable=SC1091
source "$ws/devel/setup.bash"
bin="$ws/devel/lib/radar_slam"
mkdir -p "$out"
declare -A yaw=([low]=0.05 [mid]=0.3 [high]=1.0) scale=([low]=1 [mid]=2 [high]=3)
table="$out/results.md"
{
  echo "| log | odometry (yaw noise, scale) | odometry: loop / all relations [m] | SLAM: loop relations [m] | SLAM: all relations [m] | loop [deg] | all [deg] | nodes | edges | loop closures | wall [s] |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
} > "$table"
for log in aces csail; do
  for lvl in low mid high; do
    d="$out/${log}_$lvl"
    mkdir -p "$d"
    "$here/scripts/carmen_to_bag" "$here/test/data/radish/$log-corrected.log.gz" "$d/$log.bag" \
      --seed "$seed" --yaw-noise "${yaw[$lvl]}" --scale "${scale[$lvl]}" > "$d/convert.txt" 2>&1
    "$bin/radar_slam_offline" --bag "$d/$log.bag" --out "$d" "$@" > "$d/offline.txt"
    "$here/scripts/relation_error" --ref "$d/$log.gt.tum" --est "$d/trajectory.tum" --out "$d/relations.json" > /dev/null
    "$here/scripts/relation_error" --ref "$d/$log.gt.tum" --est "$d/odometry.tum" --out "$d/relations_odom.json" > /dev/null
    /usr/bin/python3 - "$d" "$log" "${yaw[$lvl]}" "${scale[$lvl]}" >> "$table" <<'EOF'
import json, sys
d, log, yaw, scale = sys.argv[1:]
r = json.load(open(d + "/relations.json")); o = json.load(open(d + "/relations_odom.json"))
s = json.load(open(d + "/summary.json"))["slam"]; w = json.load(open(d + "/summary.json"))["wall_time_s"]
f = lambda x: "%.3f ± %.3f" % (x["trans_mean_m"], x["trans_std_m"])
g = lambda x: "%.2f ± %.2f" % (x["rot_mean_deg"], x["rot_std_deg"])
print("| %s | %s °/√m, %s %% | %.2f / %.2f | %s | %s | %s | %s | %d | %d | %d | %.1f |" % (
    log.upper() if log == "csail" else "ACES", yaw, scale, o["loop"]["trans_mean_m"], o["all"]["trans_mean_m"],
    f(r["loop"]), f(r["all"]), g(r["loop"]), g(r["all"]), s["nodes"], s["edges"], s["loop_closures"], w))
EOF
    tail -n 1 "$table"
  done
done
echo "wrote $table"
