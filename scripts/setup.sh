#!/usr/bin/env bash
# Installs every Debian package anamorph needs, then configures and builds Release.
# Idempotent: when every package is present it skips apt entirely.
# Usage: scripts/setup.sh [BUILD_DIR [TARGET...]]   (default: build, every target but the benchmarks)
# Writes the time of each phase to BUILD_DIR/phase_times.txt (scripts/test.sh prints them).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
targets=("${@:2}")

packages=(
  build-essential cmake ninja-build ccache pkg-config git lld
  libeigen3-dev libembree-dev libtbb-dev libnanoflann-dev
  libpcl-dev colmap libceres-dev
  libopencv-dev libopencv-contrib-dev
  libmodbus-dev libserial-dev
  libcgal-dev libopenvdb-dev lib3mf-dev
  libassimp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcpp-httplib-dev libssl-dev libpng-dev
  libplplot-dev plplot-driver-cairo
  chromium povray
)
# The studio's front-end is installed with npm at build time. A machine that already
# has Node.js with npm (e.g. from another repository) keeps it; otherwise Debian's.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi

phase_start=$(date +%s)
phases=()
end_phase() {  # end_phase NAME: records the seconds since the previous phase ended
  local now
  now=$(date +%s)
  phases+=("$1 $((now - phase_start))")
  phase_start=$now
}

scripts/install_packages.sh setup "${packages[@]}"
end_phase packages

launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  # Paths relative to the checkout, so another clone of the repository hits the same cache.
  export CCACHE_BASEDIR="$PWD"
fi
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
end_phase configure
target_args=()
[ ${#targets[@]} -eq 0 ] || target_args=(--target "${targets[@]}")
cmake --build "$build_dir" -j "$(nproc)" "${target_args[@]}"
end_phase build

printf '%s\n' "${phases[@]}" > "$build_dir/phase_times.txt"
