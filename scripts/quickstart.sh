#!/usr/bin/env bash
# Quick start: install what building and running needs, build the d2m command alone, and run the main
# job on the built-in defaults. Says what it does and how long each step took. (scripts/test.sh installs
# and builds the rest.)
set -euo pipefail
cd "$(dirname "$0")/.."
step() {
  local what=$1
  shift
  local t0=$SECONDS
  echo "quickstart: $what ..."
  "$@"
  echo "quickstart: $what took $((SECONDS - t0)) s"
}
step "installing the packages d2m needs to build and run" scripts/setup.sh --runtime
step "configuring" cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DD2M_TESTS=OFF -DD2M_BENCH=OFF
step "building the d2m command" cmake --build build/release --target d2m -j "$(nproc)"
out=${1:-d2m-demo}
if [ -n "${DISPLAY:-}" ]; then
  step "dancing the demo song (the viewer opens)" build/release/d2m demo -o "$out"
else
  step "dancing the demo song (no screen: the BVH and a screenshot)" xvfb-run -a build/release/d2m demo -o "$out" --no-view
fi
echo "quickstart: done in $SECONDS s; results in $out/ (web app: build/release/d2m serve, then http://127.0.0.1:8080/)"
