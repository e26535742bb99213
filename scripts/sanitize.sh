#!/usr/bin/env bash
# Builds the package with AddressSanitizer + UndefinedBehaviorSanitizer in a
# workspace of its own (default .ws-asan, beside the release workspace) and
# runs every gtest suite and rostest of the package under them: any ASan error, UBSan report or leak
# fails the run. Leak suppressions (scripts/sanitizers/lsan.supp) are for
# MRPT's own allocations only, each named there with its stack.
# Prints "N passed, N failed" last.
#   usage: scripts/sanitize.sh [WORKSPACE] [TEST ...]
#   env:   SAN_JOBS (2); SAN_QUICK=1 leaves out the whole-garage gtest and
#          the SLAM, replay, ego-motion, DDAF scan-time and nodelet rostests
#          (a developer's shorter run; CI runs everything)
set -uo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ws="${1:-$here/.ws-asan}"
shift || true
mkdir -p "$ws" && ws="$(cd "$ws" && pwd)"  # absolute: the script changes directory
jobs="${SAN_JOBS:-2}"
quick="${SAN_QUICK:-0}"
# Every gtest binary of the package.
all=(test_can test_robustness test_fault_injection test_aggregator test_node_policy test_package_paths test_ddaf test_ekf
     test_ego_motion test_velocity_fusion test_options test_conversions test_timing_oracle test_landmarks
     test_landmarks_ros test_pcl_points test_sim test_sim_outputs test_slam_options test_slam_deskew
     test_slam_matching test_slam_engine test_slam_ros)
[ "$quick" = 1 ] || all+=(test_slam_garage)
tests=("$@")
# Every rostest of the package runs under the sanitizers too (rostest starts
# its own master), with the nodes and nodelets it starts built the same way.
# A nodelet runs inside Debian's nodelet manager, which is not instrumented:
# for those tests the sanitizer runtimes are preloaded into every process
# (RADAR_SLAM_SAN_PRELOAD) and leak checking is off there (the Python tools
# and the manager would report their own); memory errors and undefined
# behaviour in our nodelets still end the run. The same code runs as nodes,
# with leak checking, in the other rostests.
node_rostests=(node_fault_silent_radar node_fault_tf node_fault_landmarks_tf node_fault_landmarks_path node_fault_loop node_fault_can_down aggregator_node
               aggregator_diagnostics)
nodelet_rostests=()
if [ "$quick" != 1 ]; then
  node_rostests+=(ddaf_scan_time ego_motion_node slam_node replay_hz_nodes replay_e2e_nodes)
  nodelet_rostests=(aggregator_nodelet ego_motion_nodelet replay_hz_nodelets replay_e2e_nodelets)
fi
rostests=()
targets=("$@")
if [ ${#tests[@]} -eq 0 ]; then
  tests=("${all[@]}")
  rostests=("${node_rostests[@]}" ${nodelet_rostests[@]+"${nodelet_rostests[@]}"})
  # What the tests run and the rostests' launch files start (aggregator,
  # ddaf, slam, landmarks and replay.launch): the nodes, the nodelet
  # libraries and the test binaries, not the whole package (the offline
  # tools, the simulator's and the benchmarks' mains are not run by a test
  # from this workspace: they would add about a third to the build).
  targets=(can_aggregator odometry_ekf radar_ego_motion ddaf mrpt_graphslam radar_landmarks "${all[@]}"
           test_node_faults test_aggregator_node test_aggregator_diagnostics)
  [ "$quick" = 1 ] || targets+=(radar_slam_nodelets radar_slam_landmarks_ros radar_slam_slam_nodelet
                                test_ddaf_scan_time test_ego_motion_node test_slam_node test_replay_e2e)
fi
san="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# -O1 -g1: line tables for the reports' stacks, and a build about a third
# shorter than RelWithDebInfo's -O2 -g (45 s -> 29 s for slam_engine.cpp);
# NDEBUG as in the release build, so the same code is checked.
# EIGEN_MALLOC_ALREADY_ALIGNED=1: under ASan Eigen assumes malloc is not
# 16-byte aligned and frees its aligned blocks by hand, while Debian's
# uninstrumented PCL and MRPT allocate them with plain malloc; where a nodelet
# gets PCL's copy of an inline allocator function (vector<PointXYZ>::reserve
# from libpcl_features) the two meet, and ASan reports a heap-buffer-overflow
# in handmade_aligned_free (SAN_ALL, replay_hz_nodelets). ASan's malloc is
# 16-byte aligned, as glibc's is: the release build's setting.
opt="-O1 -g1 -DNDEBUG -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
bash "$here/scripts/link_workspace.sh" "$ws"  # links to the repository's entries, no loop
cd "$ws"
log="$ws/sanitize-build.log"
echo "sanitize: building ${#tests[@]} test binaries with ASan + UBSan in $ws (log: $log)"
if ! catkin_make -DCMAKE_BUILD_TYPE=Sanitize -DRADAR_SLAM_VENV="$here/.venv" \
     -DCMAKE_CXX_FLAGS="$san $opt" -DCMAKE_C_FLAGS="$san $opt" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
     -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" -j"$jobs" "${targets[@]}" > "$log" 2>&1; then
  echo "sanitize: the build failed; the end of $log:"
  tail -n 30 "$log"
  echo "0 passed, 1 failed"
  exit 1
fi
# shellcheck disable=SC1091
set +u  # ROS's setup scripts read unset variables
source devel/setup.bash
set -u
results="$ws/sanitize-results"
rm -rf "$results"
mkdir -p "$results"
supp="$here/scripts/sanitizers"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1:detect_stack_use_after_return=0:strict_string_checks=0"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
fail=0
for t in "${tests[@]}"; do
  bin="$ws/devel/lib/radar_slam/$t"
  if [ ! -x "$bin" ]; then
    echo "sanitize: $t was not built"
    fail=1
    continue
  fi
  start=$(date +%s)
  timeout "${SAN_TEST_TIMEOUT:-1200}" "$bin" --gtest_output="xml:$results/$t.xml" > "$results/$t.log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  if [ $rc -ne 0 ] || grep -qE 'ERROR: (Address|Leak)Sanitizer|runtime error:' "$results/$t.log"; then
    echo "sanitize: $t FAILED (exit $rc, ${secs} s); the sanitizer's report:"
    grep -nE -A12 'ERROR: (Address|Leak)Sanitizer|runtime error:' "$results/$t.log" | head -n 40
    # A sanitizer abort leaves no XML: count the binary as one failed case.
    grep -q 'runtime error:\|Sanitizer' "$results/$t.log" && \
      printf '<testsuite name="%s"><testcase classname="%s" name="sanitizer"><failure message="sanitizer report (%s)"/></testcase></testsuite>\n' \
        "$t" "$t" "$results/$t.log" > "$results/$t.sanitizer.xml"
    fail=1
  else
    echo "sanitize: $t clean (${secs} s)"
  fi
done
preload="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)"
for t in "${rostests[@]}"; do
  start=$(date +%s)
  file=$(find "$here/test" -name "$t.test" | head -n 1)
  names=$(grep -o 'test-name="[^"]*"' "$file" | sed 's/test-name="\(.*\)"/\1/')
  junits=()
  for n in $names; do
    junits+=("${ROS_HOME:-$HOME/.ros}/test_results/radar_slam/rosunit-$n.xml")
  done
  rm -f "${junits[@]}"
  if [[ " ${nodelet_rostests[*]-} " == *" $t "* ]]; then
    LD_PRELOAD="$preload" ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" \
      timeout "${SAN_TEST_TIMEOUT:-1200}" rostest --text radar_slam "$t.test" > "$results/$t.log" 2>&1
  else
    timeout "${SAN_TEST_TIMEOUT:-1200}" rostest --text radar_slam "$t.test" > "$results/$t.log" 2>&1
  fi
  rc=$?
  secs=$(( $(date +%s) - start ))
  # The tests' own JUnit files (rostest's summary of each is one case only).
  for j in "${junits[@]}"; do
    cp "$j" "$results/$t.$(basename "$j")" 2>/dev/null
  done
  if [ $rc -ne 0 ] || grep -qE 'ERROR: (Address|Leak)Sanitizer|runtime error:' "$results/$t.log"; then
    echo "sanitize: rostest $t FAILED (exit $rc, ${secs} s); the report:"
    grep -nE -A12 'ERROR: (Address|Leak)Sanitizer|runtime error:|Failure' "$results/$t.log" | head -n 40
    printf '<testsuite name="%s"><testcase classname="%s" name="sanitizer"><failure message="rostest or sanitizer report (%s)"/></testcase></testsuite>\n' \
      "$t" "$t" "$results/$t.log" > "$results/$t.sanitizer.xml"
    fail=1
  else
    echo "sanitize: rostest $t clean (${secs} s)"
  fi
done
python3 "$here/scripts/test_summary.py" "$results"
st=$?
[ $fail -ne 0 ] && exit 1
exit $st
