#!/usr/bin/env bash
# Beat, downbeat and meter accuracy on every clip of ../shared/data/audio, folder by folder, real
# recordings (gtzan) first, d2m beside its peers, all scored in one run by mir_eval (bench/score_dir.py:
# +-70 ms F, CMLt, AMLt, first 5 s ignored; downbeat F where positions are given; lock-in):
#   - d2m offline (the non-causal beat network + Viterbi, `d2m beats --bars`) and live (the causal
#     network + forward filter, `d2m beats --bars --online`). The built-in networks learnt from none of
#     these clips (data/beat-network/README.md), so every folder is out of sample;
#   - d2m's previous observation model, the band flux through the built-in rhythm model (`--flux-model`;
#     in-sample on every folder but gtzan, since that model was trained on them);
#   - aubio (Debian aubio-tools) and Queen Mary (Debian libqm-dsp, bench/qm_beats: its beats and its bar
#     tracker's downbeats at 4 beats a bar), run here;
#   - madmom offline, online and downbeats, BTrack and the 2019 multi-task TCN (gtzan only), whose beats
#     are in ../shared/data/audio/peers (not installable here; yardsticks, never dependencies).
# Usage: bench/beat_accuracy.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/test}
data=../shared/data/audio
[ -d "$data" ] || { echo "beat_accuracy: $data is absent" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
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
run d2m_live "$build/d2m" beats --bars --online
run d2m_flux_offline "$build/d2m" beats --bars --flux-model
run d2m_flux_live "$build/d2m" beats --bars --online --flux-model
run aubio aubio beat
start=$(date +%s.%N)
run qm "$build/bench/qm_beats" --bars
t_qm=$(echo "$(date +%s.%N) - $start" | bc)
peer madmom_offline madmom-offline
peer madmom_online madmom-online
peer madmom_downbeats madmom-downbeats
peer btrack btrack
peer tcn_2019 tcn-2019
for folder in gtzan fof rendered lmms hydrogen; do
  echo "== $folder ($(ls "$data/$folder"/*.flac | wc -l) clips)"
  for t in d2m_offline d2m_live d2m_flux_offline d2m_flux_live qm aubio madmom_offline madmom_online madmom_downbeats btrack tcn_2019; do
    line=$(/usr/bin/python3 bench/score_dir.py "$data" "$tmp/$t" --folder "$folder" 2>/dev/null | tail -1)
    case $line in "mean over 0 clips"*) continue ;; esac
    printf "%-18s %s\n" "$t" "${line#mean over }"
  done
done
echo "== all 40 clips outside gtzan"
for t in d2m_offline d2m_live d2m_flux_offline d2m_flux_live qm aubio madmom_offline madmom_online btrack; do
  mkdir -p "$tmp/nogtzan_$t"
  for f in "$tmp/$t"/*.beats; do case $(basename "$f") in gtzan_*) ;; *) cp "$f" "$tmp/nogtzan_$t/" ;; esac; done
  cp "$tmp/$t"/*.levels "$tmp/nogtzan_$t/" 2>/dev/null || true
  rm -f "$tmp/nogtzan_$t"/gtzan_*
  printf "%-18s %s\n" "$t" "$(/usr/bin/python3 bench/score_dir.py "$data" "$tmp/nogtzan_$t" 2>/dev/null | tail -1 | sed 's/^mean over //')"
done
echo "== per clip (F), d2m offline and live"
/usr/bin/python3 bench/score_dir.py "$data" "$tmp/d2m_offline" --per-clip | sed 's/^/offline  /'
/usr/bin/python3 bench/score_dir.py "$data" "$tmp/d2m_live" --per-clip | sed 's/^/live     /'
printf "time for every clip: d2m offline %.1f s, Queen Mary %.1f s\n" "$t_d2m" "$t_qm"
