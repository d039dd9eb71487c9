#!/usr/bin/env bash
# Runs the press test suite (the press_tests and press_cli_tests labels, as
# `ctest -j2`) N times in a row while `stress --cpu 2` keeps both cores busy,
# and prints each run's result and wall time, then how many passed. The suite
# must not depend on the machine's load: every run should pass. Installs
# `stress` if it is missing; stress is stopped on exit, however the script ends.
# Needs the press tests built (press_tests, press_cli_tests and anamorph).
# Usage: scripts/press_stress.sh [N] [BUILD_DIR]   (default 10, build)
#        STRESS_CPU=0 scripts/press_stress.sh 3   (the same runs on a quiet machine)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-10}
build_dir=${2:-build}
cpu=${STRESS_CPU:-2}
labels='^(press_tests|press_cli_tests)$'
logs="$build_dir/test_out/press_stress"

for program in tests/press/press_tests tests/press/press_cli_tests anamorph; do
  [ -x "$build_dir/$program" ] || {
    echo "press_stress: $build_dir/$program is not built (cmake --build $build_dir --target press_tests press_cli_tests anamorph)" >&2
    exit 1
  }
done
mkdir -p "$logs"

stress_pid=""
stop_stress() {
  # stress forks one worker per CPU: end its whole process group.
  if [ -n "$stress_pid" ]; then
    kill -TERM -- "-$stress_pid" 2>/dev/null || true
    wait "$stress_pid" 2>/dev/null || true
    stress_pid=""
  fi
}
trap stop_stress EXIT
trap 'exit 130' INT TERM

if [ "$cpu" -gt 0 ]; then
  scripts/install_packages.sh press_stress stress
  set -m  # the background job gets a process group of its own
  stress --cpu "$cpu" >"$logs/stress.log" 2>&1 &
  stress_pid=$!
  set +m
  sleep 1
  echo "press_stress: stress --cpu $cpu running (process group $stress_pid)" >&2
fi

passed=0
times=()
for i in $(seq 1 "$runs"); do
  start=$(date +%s.%N)
  if ctest --test-dir "$build_dir" -L "$labels" -j2 --output-on-failure >"$logs/run_$i.log" 2>&1; then
    result=passed
    passed=$((passed + 1))
  else
    result=FAILED
  fi
  end=$(date +%s.%N)
  seconds=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')
  times+=("$seconds")
  tests=$(grep -Eo '[0-9]+ tests? failed out of [0-9]+' "$logs/run_$i.log" || grep -Eo '100% tests passed, 0 tests failed out of [0-9]+' "$logs/run_$i.log" || true)
  echo "press_stress: run $i/$runs $result in $seconds s ($tests; load $(cut -d' ' -f1 /proc/loadavg))"
  if [ "$result" = FAILED ]; then
    sed -n '/The following tests FAILED/,$p' "$logs/run_$i.log" | sed 's/^/press_stress:   /'
    echo "press_stress:   full output: $logs/run_$i.log"
  fi
done
stop_stress

median=$(printf '%s\n' "${times[@]}" | sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }')
load="stress --cpu $cpu"; [ "$cpu" -gt 0 ] || load="no load"
echo "press_stress: $passed of $runs runs passed under $load; wall time per run: ${times[*]} s (median $median s)"
[ "$passed" -eq "$runs" ]
