#!/usr/bin/env bash
# The stock MRPT engine on the same input as scripts/run_radish.sh: each Radish
# log at the three odometry noise levels, written by carmen_to_bag as a CARMEN
# log whose poses are the noisy odometry, converted by MRPT's carmen2rawlog and
# run through MRPT's own graphslam-engine (Debian package mrpt-apps) with its
# shipped laser_odometry_LC.ini, CICPCriteriaNRD + CICPCriteriaERD + CLevMarqGSO
# (the stock CLoopCloserERD segfaults in Debian's -O2 build of MRPT 2.5.8; src/slam/loop_closer_erd.cpp says more),
# measured by relation_error against the corrected poses.
#
#   usage: scripts/run_radish_stock.sh [OUT_DIR] [SEED]     (default out/radish_stock, 1)
set -eo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$here/out/radish_stock}"
seed="${2:-1}"
ini=/usr/share/mrpt/config_files/graphslam-engine/laser_odometry_LC.ini
for tool in carmen2rawlog graphslam-engine; do
  command -v "$tool" > /dev/null || { echo "run_radish_stock.sh: $tool not found (apt-get install mrpt-apps)" >&2; exit 1; }
done
[ -f "$ini" ] || { echo "run_radish_stock.sh: $ini not found (apt-get install mrpt-apps)" >&2; exit 1; }
mkdir -p "$out"
declare -A yaw=([low]=0.05 [mid]=0.3 [high]=1.0) scale=([low]=1 [mid]=2 [high]=3)
table="$out/results.md"
{
  echo "| log | odometry (yaw noise, scale) | stock graphslam-engine: loop relations [m] | all relations [m] | loop [deg] | nodes | edges | wall [s] |"
  echo "|---|---|---|---|---|---|---|---|"
} > "$table"
for log in aces csail; do
  for lvl in low mid high; do
    d="$out/${log}_$lvl"
    rm -rf "$d" && mkdir -p "$d"
    "$here/scripts/carmen_to_bag" "$here/test/data/radish/$log-corrected.log.gz" "$d/$log.bag" --seed "$seed" \
      --yaw-noise "${yaw[$lvl]}" --scale "${scale[$lvl]}" --carmen-out "$d/$log.log" > "$d/convert.txt" 2>&1
    (cd "$d" && carmen2rawlog -i "$log.log" -o "$log.rawlog" -w -q > carmen2rawlog.txt 2>&1)
    t0=$(date +%s.%N)
    # graphslam-engine's constructor waits for a key (mrpt::system::pause): stdin from /dev/null
    (cd "$d" && graphslam-engine --2d --disable-visuals -i "$ini" -r "$log.rawlog" -n CICPCriteriaNRD \
       -e CICPCriteriaERD -o CLevMarqGSO < /dev/null > engine.txt 2>&1)
    t1=$(date +%s.%N)
    # one node per scan here (registration every 0.1 m, scans 0.7-0.9 m apart): vertex k is scan k
    /usr/bin/python3 - "$d/graphslam_results/output_graph.graph" "$d/$log.gt.tum" "$d/stock.tum" <<'EOF'
import math, sys
graph, gt, out = sys.argv[1:4]
t = [float(l.split()[0]) for l in open(gt) if l.strip()]
v = {}
for l in open(graph):
    p = l.split()
    if p and p[0].startswith("VERTEX"):
        v[int(p[1])] = tuple(map(float, p[2:5]))
if sorted(v) != list(range(len(t))):
    sys.exit("%s: %d vertices for %d scans: no one-to-one association" % (graph, len(v), len(t)))
with open(out, "w") as f:
    for k in range(len(t)):
        x, y, a = v[k]
        f.write("%.6f %.6f %.6f 0 0 0 %.9f %.9f\n" % (t[k], x, y, math.sin(a / 2), math.cos(a / 2)))
EOF
    "$here/scripts/relation_error" --ref "$d/$log.gt.tum" --est "$d/stock.tum" --out "$d/relations.json" > /dev/null
    /usr/bin/python3 - "$d" "$log" "${yaw[$lvl]}" "${scale[$lvl]}" "$(echo "$t1 - $t0" | bc)" >> "$table" <<'EOF'
import json, sys
d, log, yaw, scale, wall = sys.argv[1:]
r = json.load(open(d + "/relations.json"))
g = open(d + "/graphslam_results/output_graph.graph").read().split("\n")
nv = sum(1 for l in g if l.startswith("VERTEX")); ne = sum(1 for l in g if l.startswith("EDGE"))
f = lambda x: "%.3f ± %.3f" % (x["trans_mean_m"], x["trans_std_m"])
print("| %s | %s °/√m, %s %% | %s | %s | %.2f ± %.2f | %d | %d | %.0f |" % (
    "ACES" if log == "aces" else "CSAIL", yaw, scale, f(r["loop"]), f(r["all"]),
    r["loop"]["rot_mean_deg"], r["loop"]["rot_std_deg"], nv, ne, float(wall)))
EOF
    tail -n 1 "$table"
  done
done
echo "wrote $table"
