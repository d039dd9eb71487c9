#!/usr/bin/env bash
# Runs the optics tests with Embree forced to SSE4.2 and to AVX2, and checks that
# `anamorph sculpt` gives the same verification figures on every bundled example
# under both (and under Embree's own choice). Needs a finished scripts/setup.sh build.
# Usage: scripts/isa_check.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
out=$build_dir/isa_check
rm -rf "$out"
mkdir -p "$out"
isas=(default sse4.2 avx2)
for isa in "${isas[@]}"; do
  config=""
  [ "$isa" = default ] || config="isa=$isa"
  echo "isa_check: optics tests with Embree ${isa}" >&2
  ANAMORPH_EMBREE_CONFIG="$config" "$build_dir/tests/optics/optics_tests" --gtest_brief=1
  for installation in examples/*/installation.json; do
    name=$(basename "$(dirname "$installation")")
    ANAMORPH_EMBREE_CONFIG="$config" "$build_dir/anamorph" sculpt "$installation" \
      --out "$out/$isa/$name" --quiet
  done
done
python3 scripts/compare_sculpt_summaries.py "$out" "${isas[@]}"
