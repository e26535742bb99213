#!/usr/bin/env bash
# Regenerates the simulated recordings with simulate_garage.
#
#   scripts/make_bags.sh WORKSPACE            every scenario (simulate_garage --list) x 5 laps -> bags/generated/,
#                                             each checked with validate_bag, plus SHA256SUMS
#   scripts/make_bags.sh WORKSPACE --bundled  the bundled lap -> bags/ (one garage lap, cars in
#                                             configuration 1, reflectors at radar height,
#                                             radar/detections left out of the bag)
#   scripts/make_bags.sh WORKSPACE --check    regenerate bags/generated/ and compare with
#                                             bags/generated.sha256 (the runs are deterministic)
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ws="${1:?usage: make_bags.sh WORKSPACE [--bundled|--check]}"
mode="${2:-all}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
set +u  # ROS's setup scripts use unset variables
# shellcheck disable=SC1091
source "$ws/devel/setup.bash"
set -u
sim="$ws/devel/lib/radar_slam/simulate_garage"
seed=1

if [ "$mode" = "--bundled" ]; then
  "$sim" --scenario garage_cars1_reflectors_low --laps 1 --seed "$seed" --no-detections --out "$here/bags"
  "$here/scripts/validate_bag" "$here/bags/garage_cars1_reflectors_low.bag" > /dev/null
  # The large text files are kept compressed (every reader takes .gz as it is).
  gzip -9 -n -f "$here/bags/garage_cars1_reflectors_low.candump" "$here/bags/garage_cars1_reflectors_low.labels.csv"
  du -ch "$here"/bags/garage_cars1_reflectors_low.* | tail -n 1
  exit 0
fi

out="$here/bags/generated"
mkdir -p "$out"
for s in $("$sim" --list | awk '{print $1}'); do
  "$sim" --scenario "$s" --laps 5 --seed "$seed" --out "$out"
  "$here/scripts/validate_bag" "$out/$s.bag" > "$out/$s.validate.txt" || {
    echo "make_bags: $out/$s.bag fails validation:"; tail -n 5 "$out/$s.validate.txt"; exit 1; }
done
(cd "$out" && sha256sum ./*.candump ./*.labels.csv ./*.gt.tum ./*.json ./*.floorplan.pgm ./*.bag > SHA256SUMS)
if [ "$mode" = "--check" ]; then
  if diff -u "$here/bags/generated.sha256" "$out/SHA256SUMS"; then
    echo "make_bags: all generated files match bags/generated.sha256"
  else
    echo "make_bags: generated files differ from bags/generated.sha256"; exit 1
  fi
fi
echo "make_bags: wrote $out (hashes in $out/SHA256SUMS)"
