#!/usr/bin/env bash
# Structure against exact repeated bars: d2m's bar repeats and sections beside Foote's novelty and a
# plain chroma repeat search on the same beat-synchronous frames, on the rendered clips and the recorded
# songs of fof/, every parameter cross-validated (bench/structure_accuracy.py says how).
# Usage: bench/structure_accuracy.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data/audio
[ -d "$data/rendered" ] || { echo "structure_accuracy: $data/rendered is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for f in "$data"/rendered/*.flac "$data"/fof/*.flac; do
  [ -e "$f" ] || continue
  "$build/bench/beat_features" "$f" "$tmp/$(basename "${f%.flac}").json"
done
bench/structure_accuracy.py "$tmp" "$data/rendered" "$data/fof"
