#!/usr/bin/env bash
# Beat, downbeat and meter accuracy on every clip of ../shared/data/audio, d2m beside its peers, all
# scored in one run by mir_eval (bench/score_dir.py: +-70 ms F, CMLt, AMLt, first 5 s ignored):
#   - aubio (Debian aubio-tools) and Queen Mary (Debian libqm-dsp, bench/qm_beats), run here;
#   - madmom offline and online and BTrack, whose beats are in ../shared/data/audio/peers (not
#     installable here; a yardstick, never a dependency);
#   - d2m offline (Viterbi) and live (the causal tracker, `d2m beats --online`) with the built-in rhythm
#     model: IN-SAMPLE, since that model was trained on these clips too;
#   - d2m CROSS-VALIDATED, the headline figures: four fixed folds, one per source folder (fof, hydrogen,
#     lmms, rendered: a fold is a kind of music the model has not heard), each scored with a model
#     trained as scripts/train_rhythm_model.sh trains the built-in one (the generated MMA songs plus the
#     clips of the other three folders); and again with models that also learn the beat-level chord
#     change (`rhythm-model train --beat-change`: cv_change_*), which the built-in model does not have yet.
# Usage: bench/beat_accuracy.sh [BUILD_DIR]   (needs mma, fluidsynth, fluid-soundfont-gm for the folds)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data/audio
music=${D2M_TRAINING_MUSIC:-build/training-music}
[ -d "$data" ] || { echo "beat_accuracy: $data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
[ -f "$music/.complete" ] || { /usr/bin/python3 scripts/make_training_music.py "$music" --songs 240 --seed 1 >&2 && touch "$music/.complete"; }
run() {  # run NAME COMMAND...: per clip, COMMAND CLIP > NAME/CLIP.beats (stderr's level changes kept)
  local name=$1; shift
  mkdir -p "$tmp/$name"
  for f in "$data"/*/*.flac; do
    local n; n=$(basename "${f%.flac}")
    "$@" "$f" > "$tmp/$name/$n.beats" 2> "$tmp/$name/$n.err" || { echo "beat_accuracy: $name failed on $n" >&2; cat "$tmp/$name/$n.err" >&2; exit 1; }
    sed -n 's/.* \([0-9]*\) level changes.*/\1/p' "$tmp/$name/$n.err" > "$tmp/$name/$n.levels"
    [ -s "$tmp/$name/$n.levels" ] || rm "$tmp/$name/$n.levels"
  done
}
peer() { mkdir -p "$tmp/$1"; cp "$data/peers/$2"/*.beats "$tmp/$1/"; }
start=$(date +%s.%N)
run d2m_offline "$build/d2m" beats --bars
t_d2m=$(echo "$(date +%s.%N) - $start" | bc)
run d2m_online "$build/d2m" beats --bars --online
run aubio aubio beat
start=$(date +%s.%N)
run qm "$build/bench/qm_beats"
t_qm=$(echo "$(date +%s.%N) - $start" | bc)
peer madmom_offline madmom-offline
peer madmom_online madmom-online
peer btrack btrack
# Cross-validated twice: models trained as the built-in one is, and with the beat-level chord change
# (`rhythm-model train --beat-change`), which the built-in model does not have yet.
for variant in cv cv_change; do
  opts=()
  [ "$variant" = cv ] || opts=(--beat-change)
  for fold in fof hydrogen lmms rendered; do
    train=()
    for f in "$data"/*/*.flac; do [[ $f == "$data/$fold/"* ]] || train+=("$f"); done
    "$build/d2m" rhythm-model train "$music"/*.wav "${train[@]}" "${opts[@]}" -o "$tmp/$variant.$fold.model" 2>/dev/null
    mkdir -p "$tmp/${variant}_offline" "$tmp/${variant}_online"
    for f in "$data/$fold"/*.flac; do
      n=$(basename "${f%.flac}")
      "$build/d2m" beats --bars --rhythm-model "$tmp/$variant.$fold.model" "$f" > "$tmp/${variant}_offline/$n.beats" 2>/dev/null
      "$build/d2m" beats --bars --online --rhythm-model "$tmp/$variant.$fold.model" "$f" > "$tmp/${variant}_online/$n.beats" 2> "$tmp/${variant}_online/$n.err"
      sed -n 's/.* \([0-9]*\) level changes.*/\1/p' "$tmp/${variant}_online/$n.err" > "$tmp/${variant}_online/$n.levels"
    done
  done
done
echo "== per clip (F), d2m cross-validated"
/usr/bin/python3 bench/score_dir.py "$data" "$tmp/cv_offline" --per-clip | sed 's/^/offline  /'
/usr/bin/python3 bench/score_dir.py "$data" "$tmp/cv_online" --per-clip | sed 's/^/online   /'
echo "== means over the clips (one run)"
for t in cv_offline cv_online cv_change_offline cv_change_online d2m_offline d2m_online madmom_offline madmom_online qm btrack aubio; do
  printf "%-18s %s\n" "$t" "$(/usr/bin/python3 bench/score_dir.py "$data" "$tmp/$t" 2>/dev/null | tail -1)"
done
printf "time for every clip: d2m offline %.1f s, Queen Mary %.1f s\n" "$t_d2m" "$t_qm"
