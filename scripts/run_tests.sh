#!/usr/bin/env bash
# Runs every test of the package in the workspace (catkin_make run_tests:
# gtest, rostest and pytest suites) and prints the summary line
# "N passed, N failed" last. Exit status is non-zero on any failure.
#   usage: scripts/run_tests.sh WORKSPACE
set -o pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ws="${1:?usage: run_tests.sh WORKSPACE}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
results="$ws/build/test_results/radar_slam"
log="$ws/run_tests.log"
rm -rf "$results"
cd "$ws"
# shellcheck disable=SC1091
source devel/setup.bash
echo "running tests (log: $log)"
# The install space, for test_install.py (roslaunch from install/).
if ! catkin_make install -j"$(nproc)" > "$ws/install.log" 2>&1; then
  echo "catkin_make install failed; the end of $ws/install.log:"
  tail -n 40 "$ws/install.log"
fi
catkin_make run_tests -j"$(nproc)" > "$log" 2>&1
rc=$?
if [ $rc -ne 0 ]; then
  echo "catkin_make run_tests exited with $rc; the end of $log:"
  tail -n 40 "$log"
fi
python3 "$here/scripts/test_summary.py" "$results"
st=$?
[ $rc -ne 0 ] && exit 1
exit $st
