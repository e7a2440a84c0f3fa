#!/usr/bin/env bash
# One report of the engine's figures, each beside its peers measured in the same run, with the machine it
# ran on: beats offline and live (aubio, Queen Mary, madmom, BTrack; bench/beat_accuracy.sh) and on generated
# songs no model has heard (bench/heldout_music.sh), the live
# alignment, structure, dance quality, analysis speed against the peers' beats-only runs on the same song,
# the live callback's CPU at 64 / 128 / 256 frames, the latency path on a dummy JACK server, hostile files,
# and memory over a long run. Writes Markdown (each bench's own table, verbatim) and exits non-zero if any
# bench failed (the report says which: a failed bench is never a score of 0).
# Usage: bench/report.sh [-o REPORT.md] [--only LIST] [BUILD_DIR]
#   LIST: comma-separated sections of machine,speed,clipspeed,callback,latency,crafted,beats,heldout,live,livejack,structure,dance,soak
#   (the default, all, takes hours on 2 cores: beats trains four cross-validation models).
set -euo pipefail
cd "$(dirname "$0")/.."
out=bench/report.md
only=all
while [ $# -gt 0 ]; do
  case $1 in
    -o) out=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    *) break ;;
  esac
done
build=${1:-build/release}
d2m=$build/d2m
[ -x "$d2m" ] || { echo "report: $d2m is not built (scripts/build.sh)" >&2; exit 2; }
wanted() { [ "$only" = all ] || [[ ",$only," == *",$1,"* ]]; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"; [ -n "${jackd_pid:-}" ] && kill "$jackd_pid" 2>/dev/null || true' EXIT
failed=()
{
  echo "# d2m bench report"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD)$(git diff --quiet || echo ' (with local changes)'), build \`$build\`."
} > "$tmp/report.md"

# section NAME TITLE COMMAND...: runs it, its output verbatim in the report, with its time.
section() {
  local name=$1 title=$2; shift 2
  wanted "$name" || return 0
  echo "report: $title ..." >&2
  local t0=$SECONDS rc=0
  "$@" > "$tmp/$name.out" 2> "$tmp/$name.err" || rc=$?
  {
    echo
    echo "## $title"
    echo
    echo "\`$*\` — $((SECONDS - t0)) s$([ $rc -ne 0 ] && echo ", **FAILED (exit $rc)**")"
    echo
    echo '```'
    cat "$tmp/$name.out"
    [ $rc -ne 0 ] && tail -20 "$tmp/$name.err"
    echo '```'
  } >> "$tmp/report.md"
  [ $rc -eq 0 ] || failed+=("$name")
}

machine() {
  echo "cpu:    $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cores)"
  echo "memory: $(free -g | awk '/^Mem/ {print $2}') GiB"
  echo "system: $(. /etc/os-release && echo "$PRETTY_NAME"), kernel $(uname -r)"
  echo "load:   $(cut -d' ' -f1-3 /proc/loadavg) at the start"
}

# The whole analysis against the peers' beats alone, on the same 4-minute song (the demo song looped).
speed() {
  "$d2m" demo-song -o "$tmp/demo.wav" > /dev/null
  ffmpeg -loglevel error -y -stream_loop 7 -i "$tmp/demo.wav" -t 240 "$tmp/song.wav"
  time_of() { local t0; t0=$(date +%s.%N); "$@" > /dev/null 2>&1; echo "$(date +%s.%N) - $t0" | bc; }
  local d q a
  d=$(time_of "$d2m" analyze "$tmp/song.wav" --json "$tmp/analysis.json")
  q=$(time_of "$build/bench/qm_beats" "$tmp/song.wav")
  a=$(time_of aubio beat "$tmp/song.wav")
  printf "%-34s %8s %10s\n" "240 s song" "seconds" "x realtime"
  for row in "d2m analyze (beats, bars, structure):$d" "Queen Mary beats only:$q" "aubio beats only:$a"; do
    printf "%-34s %8.2f %10.0f\n" "${row%%:*}" "${row##*:}" "$(echo "240 / ${row##*:}" | bc -l)"
  done
  printf "d2m's whole analysis runs at %.2fx the speed of the fastest peer's beats alone\n" "$(echo "if ($q < $a) $q / $d else $a / $d" | bc -l)"
}

latency() {
  export JACK_DEFAULT_SERVER=d2m-report JACK_NO_AUDIO_RESERVATION=1
  jackd --no-realtime -n d2m-report -d dummy -r 48000 -p 256 > "$tmp/jackd.log" 2>&1 &
  jackd_pid=$!
  sleep 2
  "$d2m" latency --jack --software-loop --duration 30 --report "$tmp/latency.json"
  kill "$jackd_pid"; wait "$jackd_pid" 2>/dev/null || true; jackd_pid=
}

section machine "Machine" machine
section speed "Analysis speed against the peers' beats alone" speed
section clipspeed "Analysis speed per reference clip against the peers' beats alone (bench/analysis_speed.sh)" bench/analysis_speed.sh "$build"
section callback "Live callback CPU at 64 / 128 / 256 frames, pacing (bench/live_stream pacing)" "$build/bench/live_stream" pacing
section latency "Latency path on a dummy JACK server, software loop (d2m latency)" latency
section crafted "Hostile files (bench/crafted_files.sh)" bench/crafted_files.sh "$build"
section beats "Beats, offline and live, with aubio, Queen Mary, madmom and BTrack (bench/beat_accuracy.sh)" bench/beat_accuracy.sh "$build"
section heldout "Beats, downbeats and meters on generated songs no model has heard, with aubio and Queen Mary (bench/heldout_music.sh)" bench/heldout_music.sh "$build"
section live "Live alignment: beat-locked keyframes against the true beats, with aubio (bench/live_alignment.sh)" bench/live_alignment.sh "$build"
section livejack "The audio beat source over a real, loaded JACK server: beats within 70 ms, off-beat runs (bench/live_jack.sh)" bench/live_jack.sh "$build"
section structure "Structure against repeated bars, beside two baselines (bench/structure_accuracy.sh)" bench/structure_accuracy.sh "$build"
section dance "Dance quality, matched against random selection (bench/dance_quality.sh)" bench/dance_quality.sh "$build"
section soak "Memory and deliveries over a long run (bench/soak.sh 600 120)" bench/soak.sh 600 120 "$build"

mv "$tmp/report.md" "$out"
echo "report: wrote $out${failed[*]:+; FAILED: ${failed[*]}}" >&2
[ ${#failed[@]} -eq 0 ]
