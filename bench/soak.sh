#!/usr/bin/env bash
# A long run of everything at once: d2m live on a real JACK server (dummy driver) with the view (under
# Xvfb), OSC, VMC, the event log and the recording all on, a song played into it over and over, and the
# server killed and restarted every RESTART seconds. Checks that d2m survives to the end and exits 0,
# reports its RSS over the run, the events written against those it says it dropped, the messages two
# real OSC receivers (oscdump) got, and that the recording is a BVH d2m reads back, as long as the run.
# Usage: bench/soak.sh [SECONDS=600] [RESTART=120] [BUILD_DIR=build/release]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
restart=${2:-120}
d2m="$PWD/${3:-build/release}/d2m"
out=$(mktemp -d /tmp/d2m-soak.XXXXXX)
export JACK_DEFAULT_SERVER="d2m-soak-$$"
display=":$((90 + $$ % 9))"
pids=()
jack_pid=
cleanup() {
  [ -n "$jack_pid" ] && kill "$jack_pid" 2>/dev/null || true
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
fail() { echo "soak: FAILED: $*"; echo "logs in $out"; exit 1; }

start_jack() {
  jackd --no-realtime -n "$JACK_DEFAULT_SERVER" -d dummy -r 48000 -p 256 >>"$out/jackd.log" 2>&1 &
  jack_pid=$!
  for _ in $(seq 50); do jack_lsp >/dev/null 2>&1 && return 0; sleep 0.2; done
  fail "jackd did not start"
}

Xvfb "$display" -screen 0 1280x720x24 >/dev/null 2>&1 &
pids+=($!)
export DISPLAY=$display
oscdump -L 9301 >"$out/osc.txt" 2>/dev/null &
pids+=($!)
oscdump -L 9302 >"$out/vmc.txt" 2>/dev/null &
pids+=($!)
"$d2m" demo-song -o "$out/song.wav" >/dev/null
start_jack

"$d2m" live --motions builtin --jack --view --osc 127.0.0.1:9301 --vmc 127.0.0.1:9302 \
  --events "$out/events.jsonl" --record "$out/rec.bvh" >"$out/live.log" 2>&1 &
live=$!
for _ in $(seq 100); do jack_lsp 2>/dev/null | grep -q '^d2m-live:in' && break; sleep 0.2; done
jack_lsp 2>/dev/null | grep -q '^d2m-live:in' || fail "d2m live did not open its JACK port"

# The song, over and over; when the server is down the player fails and is started again.
(while true; do "$d2m" play --jack "$out/song.wav" --connect d2m-live:in >>"$out/play.log" 2>&1 || sleep 1; done) &
player=$!
pids+=($player)

start=$SECONDS
next_restart=$restart
restarts=0
echo "t_s rss_kb" >"$out/rss.txt"
while (( SECONDS - start < seconds )); do
  sleep 5
  kill -0 "$live" 2>/dev/null || fail "d2m live died at $((SECONDS - start)) s: $(tail -3 "$out/live.log")"
  echo "$((SECONDS - start)) $(ps -o rss= -p "$live" | tr -d ' ')" >>"$out/rss.txt"
  if (( SECONDS - start >= next_restart && SECONDS - start < seconds - 10 )); then
    kill -9 "$jack_pid"
    wait "$jack_pid" 2>/dev/null || true
    sleep 2
    start_jack
    restarts=$((restarts + 1))
    next_restart=$((next_restart + restart))
  fi
done
wall=$((SECONDS - start))
kill "$player" 2>/dev/null || true
kill -INT "$live"
code=0
wait "$live" || code=$?
[ "$code" = 0 ] || fail "d2m live exited $code: $(tail -3 "$out/live.log")"

frames=$(awk '/^Frames:/ {print $2; exit}' "$out/rec.bvh")
"$d2m" view "$out/rec.bvh" --screenshot "$out/rec.png" --at "$((wall / 2))" >/dev/null 2>&1 || fail "d2m cannot read its own recording back"
events=$(wc -l <"$out/events.jsonl")
python3 - "$out" "$wall" "$frames" "$events" "$restarts" <<'EOF'
import re, sys
out, wall, frames, events, restarts = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
rss = [int(l.split()[1]) for l in open(f"{out}/rss.txt").read().split("\n")[1:] if l.strip() and len(l.split()) == 2]
log = open(f"{out}/live.log").read()
def num(pattern):
    m = re.search(pattern, log)
    return int(m.group(1)) if m else -1
first_min = [r for i, r in enumerate(rss) if i * 5 < 60]
last_min = rss[-12:]
print(f"soak: {wall} s, JACK killed and restarted {restarts} times, d2m live exited 0")
print(f"  RSS: {rss[0] / 1024:.1f} MB at 5 s, max of the first minute {max(first_min) / 1024:.1f} MB, max {max(rss) / 1024:.1f} MB, "
      f"max of the last minute {max(last_min) / 1024:.1f} MB")
print(f"  reconnections in the log: {log.count('reconnected')}; 'went away': {log.count('went away')}")
queue_dropped = num(r"(\d+) events dropped, ")
disk_dropped = max(0, num(r"(\d+) event-log lines and recorded frames were dropped"))
print(f"  events: {events} lines written; engine queue dropped {queue_dropped}; disk writer dropped {disk_dropped}")
for kind, unit in (("OSC", "messages"), ("VMC", "bundles")):
    m = re.search(kind + r": (\d+) (?:messages|bundles) sent, (\d+) send errors, (\d+) events dropped", log)
    got = sum(1 for _ in open(f"{out}/{kind.lower()}.txt"))  # oscdump prints a line per message, bundles unpacked
    print(f"  {kind}: d2m sent {m.group(1) if m else '?'} {unit} (send errors {m.group(2) if m else '?'}, events dropped "
          f"{m.group(3) if m else '?'}); oscdump printed {got} messages")
print(f"  recording: {frames} frames = {frames / 100:.1f} s at 100 Hz for a {wall} s run ({100.0 * frames / (100 * wall):.1f} %); read back by d2m view")
EOF
echo "logs in $out"
