#!/usr/bin/env bash
# Quick start: install, build, and run the main job on the built-in defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build/release -DCMAKE_BUILD_TYPE=Release -DD2M_BENCH=OFF
out=${1:-d2m-demo}
if [ -n "${DISPLAY:-}" ]; then
  build/release/d2m demo -o "$out"            # shows the dance in the viewer, with the song
else
  xvfb-run -a build/release/d2m demo -o "$out" --no-view   # no screen: the BVH plus a screenshot
fi
echo "quickstart: done; results in $out/"
