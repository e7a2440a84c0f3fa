#!/usr/bin/env bash
# Trains the rhythm model d2m builds in (rt/beat/rhythm_model_builtin.inc) from annotated music:
# generated songs (scripts/make_training_music.py: MMA arrangements of many styles and meters, rendered by
# FluidSynth; Debian packages only) and every clip of ../shared/data/audio. Rebuild d2m afterwards.
# bench/beat_accuracy.sh reports what this model scores only as in-sample figures beside the
# cross-validated ones, which train the same way without the clips they score.
# Usage: scripts/train_rhythm_model.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
music=${D2M_TRAINING_MUSIC:-build/training-music}
data=../shared/data/audio
[ -d "$data" ] || { echo "train_rhythm_model: $data is absent" >&2; exit 2; }
for p in mma fluidsynth fluid-soundfont-gm; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || {
    echo "train_rhythm_model: needs the Debian package $p (apt-get install mma fluidsynth fluid-soundfont-gm)" >&2; exit 2; }
done
[ -f "$music/.complete" ] || { /usr/bin/python3 scripts/make_training_music.py "$music" --songs 240 --seed 1 && touch "$music/.complete"; }
"$build/d2m" rhythm-model train "$music"/*.wav "$data"/*/*.flac --as-source -o rt/beat/rhythm_model_builtin.inc
