#!/usr/bin/env bash
# The live dancer's motion on every song of ../shared/data/audio with the CMU salsa library (60 fps):
# d2m live in freewheel, --record, scored by bench/dance_metrics against the true beats and the source
# clips, with the live foot lock and without it (--no-foot-lock). The offline dances' figures are
# bench/dance_quality.sh's. Usage: bench/live_dance_quality.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data
[ -d "$data/audio" ] && [ -d "$data/mocap/cmu-salsa" ] || { echo "live_dance_quality: ../shared/data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/d2m" motion-db build "$data/mocap/cmu-salsa" --fps 60 -o "$tmp/salsa.d2mdb" > /dev/null
echo '{"segments": []}' > "$tmp/none.json"  # a live recording has no report
f0=$(ls "$data"/audio/*/*.flac | head -1)
cut -f1 "${f0%.flac}.beats" > "$tmp/beats"
"$build/d2m" live --file "$f0" --freewheel --headless -q --motions "$tmp/salsa.d2mdb" --record "$tmp/l.bvh" > /dev/null 2>&1
"$build/bench/dance_metrics" "$tmp/l.bvh" "$tmp/beats" "$tmp/none.json" "$data/mocap/cmu-salsa" 60 |
  /usr/bin/python3 -c "import json,sys; j=json.load(sys.stdin); print('source clips: acceleration p99 %.1f, p99.9 %.1f, foot skating %.3f (skeleton sizes / s^2 and / s)' % (j['source_accel_p99'], j['source_accel_p999'], j['source_foot_skating']))" > "$tmp/source"
printf "%-28s %-8s %6s %7s %8s %8s %7s\n" clip feet BAS kf50ms accP99 accP999 skating
for f in "$data"/audio/*/*.flac; do
  name=$(basename "${f%.flac}")
  cut -f1 "${f%.flac}.beats" > "$tmp/beats"
  for feet in locked sliding; do
    "$build/d2m" live --file "$f" --freewheel --headless -q --motions "$tmp/salsa.d2mdb" --record "$tmp/l.bvh" \
      $([ $feet = sliding ] && echo --no-foot-lock) > /dev/null 2>&1
    "$build/bench/dance_metrics" "$tmp/l.bvh" "$tmp/beats" "$tmp/none.json" |
      /usr/bin/python3 -c "import json,sys; j=json.load(sys.stdin); print('%-28s %-8s %6.3f %7.3f %8.1f %8.1f %7.3f' % ('$name', '$feet', j['bas'], j['beats_with_keyframe_50ms'], j['accel_p99'], j['accel_p999'], j['foot_skating']))"
  done
done | tee "$tmp/table"
cat "$tmp/source"
for feet in locked sliding; do
  awk -v s=$feet '$2 == s {b += $3; k += $4; a += $5; x += $6; f += $7; n++} END {printf "mean %-8s BAS %.3f  beats with keyframe (50 ms) %.3f  accel p99 %.1f  p99.9 %.1f  foot skating %.3f\n", s, b/n, k/n, a/n, x/n, f/n}' "$tmp/table"
done
