#!/usr/bin/env bash
# Builds the libFuzzer targets of test/fuzz/ with clang (ASan + UBSan, every
# UBSan finding fatal) into a workspace of their own and runs each one for
# FUZZ_SECONDS (default 60) on the committed seed corpus, or for FUZZ_RUNS
# executions when that is set (no time bound then), after replaying the
# committed crash reproducers (test/fuzz/regressions/TARGET/). Prints one
# line per target: executions, wall time, coverage (edges, features), corpus size.
# A crash, leak or UB report stops the run with a non-zero status; the input
# is kept in $FUZZ_WS/artifacts/.
#   usage: scripts/fuzz.sh CATKIN_WS [TARGET ...]
#   env:   FUZZ_SECONDS (60), FUZZ_RUNS (unset), FUZZ_WS (.ws-fuzz), FUZZ_JOBS (2, build only),
#          FUZZ_PARALLEL (2: targets fuzzed at once, one core each)
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ws="${1:?usage: fuzz.sh CATKIN_WS [TARGET ...]}"
shift || true
seconds="${FUZZ_SECONDS:-60}"
out="${FUZZ_WS:-$here/.ws-fuzz}"
jobs="${FUZZ_JOBS:-2}"
all_targets=(fuzz_candump_line fuzz_candump_reader fuzz_dbc fuzz_codec fuzz_aggregator fuzz_pointcloud2)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all_targets[@]}")
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: FUZZ_SECONDS must be a whole number of seconds, got '$seconds'" >&2; exit 2 ;; esac
runs="${FUZZ_RUNS:-}"
case "$runs" in *[!0-9]*) echo "fuzz.sh: FUZZ_RUNS must be a whole number of executions, got '$runs'" >&2; exit 2 ;; esac
parallel="${FUZZ_PARALLEL:-2}"
case "$parallel" in ''|*[!0-9]*|0) echo "fuzz.sh: FUZZ_PARALLEL must be a whole number >= 1, got '$parallel'" >&2; exit 2 ;; esac
bound=(-max_total_time="$seconds")
[ -n "$runs" ] && bound=(-runs="$runs" -max_total_time=0)

CXX="${FUZZ_CXX:-clang++}"
command -v "$CXX" > /dev/null || { echo "fuzz.sh: $CXX not found (apt-get install clang)" >&2; exit 2; }
[ -f "$ws/devel/include/radar_slam/RadarDetectionArray.h" ] || {
  echo "fuzz.sh: $ws has no generated messages; run make build first" >&2; exit 2; }
san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
flags=(-std=c++17 -O1 -g $san -DCONFIG_DIR="\"$here/config\"" -I"$here/include" -I"$ws/devel/include"
       -I/usr/include/eigen3 -I/usr/include/yaml-cpp -w)
core=(src/can/candump.cpp src/can/dbc.cpp src/can/codec.cpp src/can/radar_protocol.cpp
      src/core/config.cpp src/core/geometry.cpp src/core/text_input.cpp src/aggregator/aggregator.cpp
      src/aggregator/options.cpp
      src/ros/conversions.cpp)
mkdir -p "$out/obj" "$out/bin" "$out/artifacts"

# Objects (fuzzer-instrumented, no fuzzer main), rebuilt when the source or a header is newer.
newest_header=$(find "$here/include" -name '*.h' -printf '%T@\n' | sort -n | tail -1)
pids=()
objs=()
for src in "${core[@]}"; do
  obj="$out/obj/$(echo "$src" | tr / _).o"
  objs+=("$obj")
  if [ ! -f "$obj" ] || [ "$here/$src" -nt "$obj" ] || \
     awk -v h="$newest_header" -v o="$(stat -c %Y "$obj")" 'BEGIN{exit !(h > o)}'; then
    "$CXX" "${flags[@]}" -fsanitize=fuzzer-no-link -c "$here/$src" -o "$obj" &
    pids+=($!)
    if [ ${#pids[@]} -ge "$jobs" ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  fi
done
for p in "${pids[@]}"; do wait "$p"; done
libs=(-lyaml-cpp -lz -lrostime -lcpp_common -lboost_system)
for t in "${targets[@]}"; do
  [ -f "$here/test/fuzz/$t.cpp" ] || { echo "fuzz.sh: no target $t (known: ${all_targets[*]})" >&2; exit 2; }
  "$CXX" "${flags[@]}" -fsanitize=fuzzer "$here/test/fuzz/$t.cpp" "${objs[@]}" "${libs[@]}" -o "$out/bin/$t"
done

# Each target is one libFuzzer process (one core): up to FUZZ_PARALLEL of them
# run at once, each still for its own FUZZ_SECONDS; the lines come out in the
# targets' order.
run_target() {  # TARGET: writes $out/TARGET.result (the table's line) and $out/TARGET.status
  local t="$1" corpus seeds log reg max_len dict rc start wall execs rate cov ft files
  corpus="$out/corpus/$t"
  seeds="$here/test/fuzz/corpus/$t"
  mkdir -p "$corpus" "$seeds"
  log="$out/$t.log"
  : > "$out/$t.result"
  echo 1 > "$out/$t.status"
  # Replay the committed reproducers first: each must run clean.
  reg="$here/test/fuzz/regressions/$t"
  if [ -d "$reg" ] && [ -n "$(ls -A "$reg")" ]; then
    if ! "$out/bin/$t" "$reg"/* > "$out/$t.regressions.log" 2>&1; then
      { echo "fuzz.sh: $t: a committed reproducer fails again (log: $out/$t.regressions.log)"
        tail -n 30 "$out/$t.regressions.log"; } > "$out/$t.errors"
      return
    fi
  fi
  # Cycle assembly runs a whole frame sequence per input: shorter inputs, more of them.
  max_len=4096
  [ "$t" = fuzz_aggregator ] && max_len=1200
  dict=()
  [ -f "$here/test/fuzz/$t.dict" ] && dict=(-dict="$here/test/fuzz/$t.dict")
  start=$(date +%s)
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 \
    "$out/bin/$t" "${bound[@]}" -print_final_stats=1 -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
      ${dict[@]+"${dict[@]}"} -artifact_prefix="$out/artifacts/$t-" "$corpus" "$seeds" > "$log" 2>&1
  rc=$?
  wall=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+' || echo 0)
  ft=$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+' || echo 0)
  files=$(ls "$corpus" | wc -l)
  printf '%-22s %12s %8s %10s %8s %8s %7s\n' "$t" "$execs" "$wall" "$rate" "$cov" "$ft" "$files" > "$out/$t.result"
  if [ $rc -ne 0 ]; then
    { echo "fuzz.sh: $t FAILED (exit $rc); the input is in $out/artifacts/, the log in $log:"
      grep -E 'ERROR|SUMMARY|runtime error|deadly signal' "$log" | head -n 10; } > "$out/$t.errors"
    return
  fi
  echo 0 > "$out/$t.status"
}

set +e
running=()
for t in "${targets[@]}"; do
  rm -f "$out/$t.errors" "$out/$t.status" "$out/$t.result"
  run_target "$t" &
  running+=($!)
  if [ ${#running[@]} -ge "$parallel" ]; then wait "${running[0]}"; running=("${running[@]:1}"); fi
done
for p in ${running[@]+"${running[@]}"}; do wait "$p"; done
set -e
status=0
printf '%-22s %12s %8s %10s %8s %8s %7s\n' target executions wall_s exec/s cov ft corpus
for t in "${targets[@]}"; do
  [ -s "$out/$t.result" ] && cat "$out/$t.result"
  [ -f "$out/$t.errors" ] && cat "$out/$t.errors" >&2
  [ "$(cat "$out/$t.status" 2>/dev/null)" = 0 ] || status=1
done
exit $status
