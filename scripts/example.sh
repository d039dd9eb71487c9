#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on a bundled example:
# `anamorph sculpt` on the convex sphere mirror, results in out/sphere-mirror.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
build/anamorph sculpt examples/sphere-mirror/installation.json --out out/sphere-mirror "$@"
