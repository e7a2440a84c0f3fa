#!/usr/bin/env bash
# Rebuilds the beat networks d2m ships (data/beat-network/) from nothing but Debian packages: the training
# corpus (tracker modules rendered with libopenmpt, quantised MIDI files and MMA-generated songs rendered
# with four General MIDI soundfonts: scripts/corpus/), then both networks (scripts/beat_network/train.py),
# the checkpoint chosen on ../shared/data/audio/gtzan (validation only, never trained on), and their
# offsets measured on click tracks. Rebuild d2m afterwards (CMake compiles the weights in).
# Usage: scripts/train_beat_network.sh [BUILD_DIR] [MINUTES]   (corpus in $D2M_CORPUS, default ~/d2m-corpus)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
minutes=${2:-70}
corpus=${D2M_CORPUS:-$HOME/d2m-corpus}
mkdir -p "$corpus"
py=/usr/bin/python3
start=$SECONDS
[ -f "$corpus/modules/.complete" ] || $py scripts/corpus/make_module_corpus.py "$corpus/modules"
[ -f "$corpus/midi/.complete" ] || $py scripts/corpus/make_midi_corpus.py "$corpus/midi"
[ -f "$corpus/mma/.complete" ] || $py scripts/corpus/make_mma_corpus.py "$corpus/mma"
[ -f "$corpus/mma240/.complete" ] || { $py scripts/make_training_music.py "$corpus/mma240" --songs 240 --seed 1 && touch "$corpus/mma240/.complete"; }
echo "train_beat_network: corpus in $((SECONDS - start)) s"
out=$(mktemp -d)
$py scripts/beat_network/train.py --d2m "$build/d2m" --train "$corpus/modules" "$corpus/midi" "$corpus/mma" "$corpus/mma240" \
  --validate ../shared/data/audio/gtzan --out "$out" --minutes "$minutes" --eval-every 150 --channels 24 --blocks 10 --frames 2048
$py scripts/beat_network/train.py --d2m "$build/d2m" --calibrate "$out/offline.txt" "$out/live.txt"
cp "$out/offline.txt" "$out/live.txt" "$out/training_log.json" data/beat-network/
echo "train_beat_network: done in $((SECONDS - start)) s; rebuild d2m to build the new weights in"
