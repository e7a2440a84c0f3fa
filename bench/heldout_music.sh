#!/usr/bin/env bash
# Beats, downbeats and meters on generated songs no model of d2m's has heard: the same generator as the
# rhythm model's training music (scripts/make_training_music.py: MMA arrangements rendered by FluidSynth,
# exact annotations) with another seed, so other grooves, tempi, keys and chord charts in 6/8 (felt in
# two), 3/4 and 4/4. The built-in model was trained on seed 1 and the reference clips; these
# are seed 2. A check on music outside ../shared/data, and the only one here with songs in two (the
# reference set has none). Unseen songs, not unseen styles: the grooves come from the same library.
# d2m offline and live beside aubio and Queen Mary in one run, scored by bench/score_dir.py, by meter.
# Usage: bench/heldout_music.sh [BUILD_DIR] [SONGS]   (needs mma, fluidsynth, fluid-soundfont-gm)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
songs=${2:-120}
music=${D2M_HELDOUT_MUSIC:-build/heldout-music-$songs}
[ -f "$music/.complete" ] || { /usr/bin/python3 scripts/make_training_music.py "$music" --songs "$songs" --seed 2 >&2 && touch "$music/.complete"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/ref/generated"
ln -s "$(realpath "$music")"/*.beats "$tmp/ref/generated/"
for m in "$(realpath "$music")"/*.meter; do [ -f "$m" ] && ln -s "$m" "$tmp/ref/generated/"; done  # time signatures, for --by-meter
run() {  # run NAME COMMAND...: per song, COMMAND SONG > NAME/SONG.beats
  local name=$1; shift
  mkdir -p "$tmp/$name"
  for f in "$music"/*.wav; do
    local n; n=$(basename "${f%.wav}")
    "$@" "$f" > "$tmp/$name/$n.beats" 2> "$tmp/$name/$n.err" || { echo "heldout_music: $name failed on $n" >&2; cat "$tmp/$name/$n.err" >&2; exit 1; }
  done
}
run d2m_offline "$build/d2m" beats --bars
run d2m_online "$build/d2m" beats --bars --online
run qm "$build/bench/qm_beats"
run aubio aubio beat
for t in d2m_offline d2m_online qm aubio; do
  echo "== $t"
  /usr/bin/python3 bench/score_dir.py "$tmp/ref" "$tmp/$t" --by-meter 2>/dev/null
done
