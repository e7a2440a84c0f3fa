#!/usr/bin/env bash
# The live engine's headline figure on every clip of ../shared/data/audio: d2m live in freewheel with the
# built-in library (or MOTIONS; the default is builtin, not the shipped salsa), its beat-locked keyframes against the true beats (bench/score_alignment.py),
# and aubio's causal tracker's F in the same run for comparison.
# Usage: bench/live_alignment.sh [BUILD_DIR] [MOTIONS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
motions=${2:-builtin}  # d2m live alone would take the shipped salsa library, which fits fewer beats
data=../shared/data/audio
[ -d "$data" ] || { echo "live_alignment: $data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-30s %8s %9s %7s %8s %8s %8s %7s %7s\n" clip locked median_ms p90_ms coverage lockin_s online_F relock aubio_F
for f in "$data"/*/*.flac; do
  name=$(basename "${f%.flac}")
  ref="${f%.flac}.beats"
  "$build/d2m" live --file "$f" --freewheel --headless -q --events "$tmp/ev.jsonl" ${motions:+--motions "$motions"} >/dev/null 2>&1 || true
  aubio beat "$f" > "$tmp/aubio.txt" 2>/dev/null || true
  read -r n med p90 cov lock fo relock < <(/usr/bin/python3 bench/score_alignment.py "$ref" "$tmp/ev.jsonl" "$tmp/pool")
  fa=$(bench/score_beats.py "$ref" "$tmp/aubio.txt" | cut -d' ' -f1)
  printf "%-30s %8s %9s %7s %8s %8s %8s %7s %7s\n" "$name" "$n" "$med" "$p90" "$cov" "$lock" "$fo" "$relock" "$fa"
done | tee "$tmp/table"
awk '{for (c = 3; c <= 9; c++) if (c != 8) s[c] += $c; m[NR] = $3; n++}
     END {printf "%-30s %8s %9.1f %7.1f %8.3f %8.2f %8.3f %7s %7.3f  (means)\n", "mean", "", s[3]/n, s[4]/n, s[5]/n, s[6]/n, s[7]/n, "", s[9]/n}' "$tmp/table"
/usr/bin/python3 - "$tmp/pool" <<'EOF'
import sys
import numpy as np
err = np.loadtxt(sys.argv[1] + ".err", ndmin=1)
cov = np.loadtxt(sys.argv[1] + ".cov", ndmin=1)
print(f"pooled: {len(err)} beat-locked keyframes, median {np.median(err):.1f} ms, p90 {np.percentile(err, 90):.1f} ms, "
      f"{100 * np.mean(err <= 50):.1f} % within 50 ms; {100 * np.mean(cov):.1f} % of {len(cov)} true beats covered")
EOF
