#!/usr/bin/env bash
# Builds the modules' unit tests with AddressSanitizer + UndefinedBehaviorSanitizer
# in build-asan/ and runs them. The command-line, studio, piece and end-to-end tests
# run the same library code through the `anamorph` program at far greater cost;
# they run in the ordinary build only.
# Usage: scripts/sanitize.sh [CTEST ARGS...]   (needs scripts/setup.sh's packages)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=build-asan
# -O1, as ASan's authors advise: a third of -O3's compile time, and the reports
# still point at the right lines. NDEBUG as in Release, so the same code runs.
# -Wno-restrict: GCC 12 warns falsely in <string> when ASan instruments it.
# EIGEN_MALLOC_ALREADY_ALIGNED=1: Eigen assumes glibc's malloc is not aligned under ASan
# and then frees with its own scheme what Debian's PCL allocated with plain malloc (a
# false heap-buffer-overflow in PCL's destructors). Matching the libraries is correct:
# glibc's malloc is 16-byte aligned, and nothing here uses wider vectors.
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Wno-restrict -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
export CCACHE_BASEDIR="$PWD"  # CMakeLists.txt picks ccache up
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DANAMORPH_BUILD_BENCHMARKS=OFF \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined"
unit_tests=(mesh_tests chart_tests optics_tests press_tests fab_tests scan_tests deflect_tests)
cmake --build "$build_dir" -j "$(nproc)" --target "${unit_tests[@]}"
# Leaks are reported by LeakSanitizer too; a finding fails the test that made it.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# CTest knows every test of the tree; run those of the programs built above.
label_regex=$(IFS='|'; echo "${unit_tests[*]}")
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" -L "^(${label_regex})$" "$@"
