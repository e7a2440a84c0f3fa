#!/usr/bin/env bash
# How fast the live tracker follows a DJ's change of song, which has no quiet for the tracker to restart
# on: every reference clip followed by the next (bench/track_changes.py), as a hard cut and as a 4-s
# crossfade, tracked by d2m live (`d2m beats --online`, the built-in model) and by aubio (causal), in one
# run. Reported per tracker: the relock after the change against the same songs' lock-in alone.
# Usage: bench/track_changes.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data/audio
[ -d "$data" ] || { echo "track_changes: $data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
track() {  # track DIR OUT COMMAND...: COMMAND FILE > OUT/NAME.beats for each audio file in DIR
  local dir=$1 out=$2; shift 2
  mkdir -p "$out"
  for f in "$dir"/*.wav "$dir"/*/*.flac; do
    [ -f "$f" ] || continue
    [[ $f == */peers/* ]] && continue
    local n; n=$(basename "$f"); n=${n%.*}
    "$@" "$f" > "$out/$n.beats" 2> /dev/null || { echo "track_changes: $* failed on $f" >&2; exit 1; }
  done
}
track "$data" "$tmp/alone/d2m" "$build/d2m" beats --online
track "$data" "$tmp/alone/aubio" aubio beat
for fade in 0 4; do
  /usr/bin/python3 bench/track_changes.py make "$data" "$tmp/pairs$fade" "$fade"
  track "$tmp/pairs$fade" "$tmp/set$fade/d2m" "$build/d2m" beats --online
  track "$tmp/pairs$fade" "$tmp/set$fade/aubio" aubio beat
  for t in d2m aubio; do
    if [ "$fade" = 0 ]; then what="hard cut"; else what="$fade-s crossfade"; fi
    printf "%-6s %-13s " "$t" "$what"
    /usr/bin/python3 bench/track_changes.py score "$tmp/pairs$fade" "$tmp/set$fade/$t" "$tmp/alone/$t" "$data"
  done
done
