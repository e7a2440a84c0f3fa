#!/usr/bin/env bash
# The whole of d2m's offline analysis (beats, bars, structure, intensity: `d2m analyze`) against the peers'
# beats alone (Queen Mary through bench/qm_beats, aubio's `aubio beat`) on every reference clip of
# ../shared/data/audio, each program timed on the same file in the same run (the fastest of three runs
# each; D2M_SPEED_REPS to change), and d2m's peak memory.
# Prints a row per clip and the median of d2m's time over the fastest peer's time (issue 16's floor:
# at most 0.5, i.e. twice as fast). Usage: bench/analysis_speed.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
data=../shared/data/audio
[ -d "$data" ] || { echo "analysis_speed: $data is absent" >&2; exit 2; }
command -v aubio > /dev/null || { echo "analysis_speed: aubio (aubio-tools) is not installed" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The fastest of $reps runs, in wall-clock seconds (and, with a file as $1, GNU time's peak RSS in MB
# written to it). This machine's times move by a tenth from run to run, with whatever else the host
# runs; the fastest of a few is the figure least moved by that, for every program alike.
reps=${D2M_SPEED_REPS:-3}
seconds() {
  local mem=$1; shift
  local best="" t0 t1 t
  for _ in $(seq "$reps"); do
    t0=$(date +%s.%N)
    /usr/bin/time -f "%M" -o "$tmp/rss" "$@" > /dev/null 2>&1
    t1=$(date +%s.%N)
    t=$(echo "$t1 - $t0" | bc -l)
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc -l)" = 1 ]; then best=$t; fi
  done
  [ "$mem" = - ] || echo "$(( $(tail -1 "$tmp/rss") / 1024 ))" > "$mem"
  echo "$best"
}
printf "%-32s %7s %7s %7s %7s %8s %7s\n" clip "len s" "d2m s" "QM s" "aubio s" "d2m/best" "d2m MB"
for f in "$data"/*/*.flac; do
  name=$(basename "${f%.flac}")
  len=$(soxi -D "$f" 2> /dev/null || ffprobe -v error -show_entries format=duration -of csv=p=0 "$f")
  d=$(seconds "$tmp/mem" "$build/d2m" analyze "$f" --json "$tmp/a.json")
  q=$(seconds - "$build/bench/qm_beats" "$f")
  a=$(seconds - aubio beat "$f")
  best=$(echo "if ($q < $a) $q else $a" | bc -l)
  printf "%-32s %7.1f %7.2f %7.2f %7.2f %8.2f %7s\n" "$name" "$len" "$d" "$q" "$a" "$(echo "$d / $best" | bc -l)" "$(cat "$tmp/mem")"
done | tee "$tmp/table"
awk '{print $6}' "$tmp/table" | sort -g | awk '{v[NR]=$1} END {m = NR % 2 ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2;
  printf "median over %d clips: d2m analyze takes %.2fx the time of the fastest peer'\''s beats alone (floor: 0.5)\n", NR, m}'
