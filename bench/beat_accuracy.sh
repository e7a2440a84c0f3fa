#!/usr/bin/env bash
# Beat accuracy on every clip of ../shared/data/audio: d2m beside aubio (Debian aubio-tools) and the Queen
# Mary tracker (Debian libqm-dsp, bench/qm_beats), and d2m's causal live tracker (`d2m beats --online`), all
# scored in the same run by mir_eval.
# Usage: bench/beat_accuracy.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data/audio
[ -d "$data" ] || { echo "beat_accuracy: $data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-30s %18s %18s %18s %18s\n" clip "d2m F/CMLt/AMLt" "aubio F/CMLt/AMLt" "QM F/CMLt/AMLt" "d2m online"
for f in "$data"/*/*.flac; do
  name=$(basename "${f%.flac}")
  ref="${f%.flac}.beats"
  "$build/d2m" beats "$f" > "$tmp/d2m.txt" 2>/dev/null || true
  aubio beat "$f" > "$tmp/aubio.txt" 2>/dev/null || true
  "$build/bench/qm_beats" "$f" > "$tmp/qm.txt" 2>/dev/null || true
  "$build/d2m" beats --online "$f" > "$tmp/online.txt" 2>/dev/null || true
  printf "%-30s %18s %18s %18s %18s\n" "$name" "$(bench/score_beats.py "$ref" "$tmp/d2m.txt" | tr ' ' /)" \
    "$(bench/score_beats.py "$ref" "$tmp/aubio.txt" | tr ' ' /)" "$(bench/score_beats.py "$ref" "$tmp/qm.txt" | tr ' ' /)" \
    "$(bench/score_beats.py "$ref" "$tmp/online.txt" | tr ' ' /)"
done | tee "$tmp/table"
awk '{for (c = 2; c <= 5; c++) {split($c, v, "/"); for (i = 1; i <= 3; i++) s[c, i] += v[i]} n++}
     END {printf "%-30s", "mean"; for (c = 2; c <= 5; c++) printf " %18s", sprintf("%.3f/%.3f/%.3f", s[c,1]/n, s[c,2]/n, s[c,3]/n); printf "\n"}' "$tmp/table"
