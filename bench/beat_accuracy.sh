#!/usr/bin/env bash
# Beat accuracy on every clip of ../shared/data/audio, d2m beside aubio (Debian aubio-tools), scored in
# the same run by mir_eval. Usage: bench/beat_accuracy.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data/audio
[ -d "$data" ] || { echo "beat_accuracy: $data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-30s %20s %20s\n" clip "d2m F/CMLt/AMLt" "aubio F/CMLt/AMLt"
for f in "$data"/*/*.flac; do
  name=$(basename "${f%.flac}")
  ref="${f%.flac}.beats"
  "$build/d2m" beats "$f" > "$tmp/d2m.txt" 2>/dev/null || true
  aubio beat "$f" > "$tmp/aubio.txt" 2>/dev/null || true
  printf "%-30s %20s %20s\n" "$name" "$(bench/score_beats.py "$ref" "$tmp/d2m.txt" | tr ' ' /)" \
    "$(bench/score_beats.py "$ref" "$tmp/aubio.txt" | tr ' ' /)"
done | tee "$tmp/table"
awk 'NR>0 {split($2,a,"/"); split($3,b,"/"); for(i=1;i<=3;i++){d[i]+=a[i]; q[i]+=b[i]} n++}
     END {printf "%-30s %20s %20s\n", "mean", sprintf("%.3f/%.3f/%.3f", d[1]/n, d[2]/n, d[3]/n), sprintf("%.3f/%.3f/%.3f", q[1]/n, q[2]/n, q[3]/n)}' "$tmp/table"
