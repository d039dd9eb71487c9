#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: `anamorph demo`,
# the whole workshop loop (press against the simulator, scan, sculpt,
# optimize, fab, report) in the piece folder out/demo.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build anamorph  # the program only: the tests are not needed here
rm -rf out/demo  # the demo makes a new piece folder each time
build/anamorph demo --out out/demo "$@"
