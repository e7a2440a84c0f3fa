#!/usr/bin/env bash
# The audio beat source over a real JACK server: each song played by `d2m play --jack` into
# `d2m live --jack` on a dummy jackd (48 kHz, 256 frames), with a second process keeping a core busy
# (as beside other jobs in CI), 60 s a song. Per song: d2m's beat events after the first 5 s that fall
# within 70 ms of a true beat (in JACK frames, against the song's annotation), mir_eval's F, when d2m
# locked in (the first of 4 beats in a row within 70 ms), the longest run of off-beat beats after that
# (nearer the half beat than the beat: more than a quarter period from every true beat), and the xruns
# and input missed that d2m saw. Songs from ../shared/data/audio other than gtzan/ (not what the
# tracker was tuned on).
# Usage: bench/live_jack.sh [BUILD_DIR] [SONG...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
shift || true
data=../shared/data/audio
[ -d "$data" ] || { echo "live_jack: $data is absent" >&2; exit 2; }
songs=("$@")
[ ${#songs[@]} -gt 0 ] || songs=(lmms/lmms_capdan_zerosumgame_originalbyzakarra lmms/lmms_jousboxx_buzzerbeater lmms/lmms_impulslogik_zen
                                 rendered/openmsx_linns_basket rendered/blupi_music004 fof/fof_war_of_freedom hydrogen/h2_tutorial_georgyporgy)
tmp=$(mktemp -d)
server=d2m-bench-jack
export JACK_DEFAULT_SERVER=$server JACK_NO_AUDIO_RESERVATION=1
cleanup() {
  for p in ${load_pid:-} ${play_pid:-} ${live_pid:-} ${jackd_pid:-}; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
trap "exit 1" INT TERM
nice -n 19 /usr/bin/python3 -c "while True: pass" &
load_pid=$!
printf "%-44s %5s %7s %6s %8s %7s %6s %9s\n" song beats within70 F lockin_s offrun xruns missed_ms
for s in "${songs[@]}"; do
  f=$data/$s.flac
  name=$(basename "$s")
  ffmpeg -loglevel error -y -t 60 -i "$f" "$tmp/song.wav"
  jackd --no-realtime -n $server -d dummy -r 48000 -p 256 > "$tmp/jackd.log" 2>&1 &
  jackd_pid=$!
  for _ in $(seq 50); do jack_lsp > /dev/null 2>&1 && break; sleep 0.2; done
  "$build/d2m" live --jack --headless --motions builtin --duration 63 --events "$tmp/ev.jsonl" > "$tmp/live.log" 2>&1 &
  live_pid=$!
  for _ in $(seq 300); do jack_lsp 2>/dev/null | grep -q '^d2m-live:in$' && break; sleep 0.2; done
  "$build/d2m" play --jack "$tmp/song.wav" --connect d2m-live:in > "$tmp/play.log" 2>&1 &
  play_pid=$!
  wait "$play_pid" || true
  play_pid=
  wait "$live_pid" || true
  live_pid=
  kill "$jackd_pid" 2>/dev/null || true
  wait "$jackd_pid" 2>/dev/null || true
  jackd_pid=
  /usr/bin/python3 bench/score_live_jack.py "$f" "$tmp/ev.jsonl" "$tmp/play.log" "$tmp/live.log" "$name"
done | tee "$tmp/table"
awk '{n++; b += $2; w += $3; F += $4; if ($6 > m) m = $6} END {printf "%-44s %5d %7.3f %6.3f %8s %7d  (means; offrun the worst)\n", "mean", b / n, w / n, F / n, "", m}' "$tmp/table"
