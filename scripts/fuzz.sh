#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/) with clang + ASan + UBSan in
# build-fuzz/, runs each for SECONDS from its seed corpus, then replays every
# input in fuzz/regressions/. Exits non-zero on any finding: a crash, a
# sanitizer report, a leak, a timeout, or an exception other than
# anamorph::Error. New findings are kept in build-fuzz/findings/<harness>/.
# Needs scripts/setup.sh done; installs clang and libFuzzer's runtime itself.
# Usage: scripts/fuzz.sh [SECONDS]   (default 30 per harness)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
build_dir=build-fuzz
harnesses=(ply stl obj pcd xyz markers colmap_text colmap_binary installation press_config material)
start=$(date +%s)

scripts/install_packages.sh fuzz clang libclang-rt-14-dev

launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$PWD"
fi
cmake -S fuzz -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  "${launcher[@]}" >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
built=$(date +%s)

# Harnesses of path-taking loaders write each input to a file: keep it in memory.
[ -d /dev/shm ] && [ -w /dev/shm ] && export TMPDIR=/dev/shm
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=()
for h in "${harnesses[@]}"; do
  work="$build_dir/corpus/$h" findings="$build_dir/findings/$h"
  mkdir -p "$work" "$findings"
  echo "fuzz: $h for ${seconds}s" >&2
  # The seeds are read, new inputs go to the build folder's corpus only.
  if ! "$build_dir/fuzz_$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$findings/" "$work" "fuzz/corpus/$h" \
      >"$build_dir/fuzz_$h.log" 2>&1; then
    echo "fuzz: $h FOUND a problem; see $build_dir/fuzz_$h.log and $findings/" >&2
    grep -E "ERROR|SUMMARY|==[0-9]+==|#[0-9]+ 0x" "$build_dir/fuzz_$h.log" | head -30 >&2 || true
    failed+=("$h")
  else
    grep -E "stat::number_of_executed_units" "$build_dir/fuzz_$h.log" | sed "s/^/fuzz: $h /" >&2 || true
  fi
done
fuzzed=$(date +%s)

for h in "${harnesses[@]}"; do
  dir="fuzz/regressions/$h"
  [ -d "$dir" ] || continue
  mapfile -t inputs < <(find "$dir" -type f | sort)
  [ ${#inputs[@]} -gt 0 ] || continue
  if ! "$build_dir/fuzz_$h" -timeout=10 -rss_limit_mb=2048 "${inputs[@]}" >"$build_dir/regressions_$h.log" 2>&1; then
    echo "fuzz: regression input of $h fails again; see $build_dir/regressions_$h.log" >&2
    failed+=("$h (regression)")
  else
    echo "fuzz: $h replayed ${#inputs[@]} regression inputs" >&2
  fi
done
end=$(date +%s)

echo "fuzz: build $((built - start)) s, fuzzing $((fuzzed - built)) s, regressions $((end - fuzzed)) s, total $((end - start)) s" >&2
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FINDINGS in: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: no findings" >&2
