#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite with CTest.
# Ends with the time of each phase (packages, configure, build, tests).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
tests_start=$(date +%s)
status=0
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@" || status=$?
echo "tests $(($(date +%s) - tests_start))" >> build/phase_times.txt
echo "phase times (s):"
sed 's/^/  /' build/phase_times.txt
exit $status
