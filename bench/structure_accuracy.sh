#!/usr/bin/env bash
# Structure on the rendered clips of ../shared/data/audio: pairwise precision, recall and F of "bar i
# repeats bar j", ground truth from identical MIDI content (label_pitched). Usage: bench/structure_accuracy.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data/audio/rendered
[ -d "$data" ] || { echo "structure_accuracy: $data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-30s %s\n" clip "P R F"
for f in "$data"/*.flac; do
  name=$(basename "${f%.flac}")
  "$build/d2m" analyze "$f" --json "$tmp/a.json" > /dev/null
  printf "%-30s %s\n" "$name" "$(bench/score_structure.py "${f%.flac}.bars" "$tmp/a.json")"
done | tee "$tmp/table"
awk '{p+=$2; r+=$3; f+=$4; n++} END {printf "%-30s %.3f %.3f %.3f\n", "mean", p/n, r/n, f/n}' "$tmp/table"
