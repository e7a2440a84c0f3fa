#!/usr/bin/env bash
# Dance quality on every song of ../shared/data/audio with the CMU salsa library (60 fps): matched and random
# selection side by side, scored against the true beats by bench/dance_metrics. With D2M_TRUE_BEATS=1 the
# dances follow the true beats instead of the tracked ones (synthesis alone). Usage: bench/dance_quality.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data
[ -d "$data/audio" ] && [ -d "$data/mocap/cmu-salsa" ] || { echo "dance_quality: ../shared/data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/d2m" motion-db build "$data/mocap/cmu-salsa" --fps 60 -o "$tmp/salsa.d2mdb" > /dev/null
rm -f "$tmp/src_p99"
printf "%-28s %-9s %6s %7s %8s %9s %7s\n" clip selection BAS kf50ms seamP99 spearman skating
for f in "$data"/audio/*/*.flac; do
  name=$(basename "${f%.flac}")
  cut -f1 "${f%.flac}.beats" > "$tmp/beats"
  for sel in matched random; do
    "$build/d2m" dance "$f" --motions "$tmp/salsa.d2mdb" --selection $sel -o "$tmp/d.bvh" --report "$tmp/r.json" \
      ${D2M_TRUE_BEATS:+--beats "$tmp/beats"} > /dev/null
    if [ ! -f "$tmp/src_p99" ]; then  # once: the loop runs in a subshell, so the figure goes through a file
      m=$("$build/bench/dance_metrics" "$tmp/d.bvh" "$tmp/beats" "$tmp/r.json" "$data/mocap/cmu-salsa" 60)
      echo "$m" | /usr/bin/python3 -c "import json,sys; j=json.load(sys.stdin); print('%.1f, foot skating %.3f' % (j['source_accel_p99'], j['source_foot_skating']))" > "$tmp/src_p99"
    else
      m=$("$build/bench/dance_metrics" "$tmp/d.bvh" "$tmp/beats" "$tmp/r.json")
    fi
    echo "$m" | /usr/bin/python3 -c "import json,sys; j=json.load(sys.stdin); print('%-28s %-9s %6.3f %7.3f %8.1f %9.3f %7.3f' % ('$name', '$sel', j['bas'], j['beats_with_keyframe_50ms'], j['seam_accel_p99'], j['intensity_spearman'], j['foot_skating']))"
  done
done | tee "$tmp/table"
echo "source clips: acceleration p99 $(cat "$tmp/src_p99") (skeleton sizes / s^2 and / s)"
for sel in matched random; do
  awk -v s=$sel '$2 == s {b += $3; k += $4; a += $5; r += $6; f += $7; n++} END {printf "mean %-9s BAS %.3f  beats with keyframe (50 ms) %.3f  seam accel p99 %.1f  intensity spearman %.3f  foot skating %.3f\n", s, b/n, k/n, a/n, r/n, f/n}' "$tmp/table"
done
