#!/usr/bin/env python3
"""Scores one bench/live_jack.sh run: d2m's beat events (in JACK frames) against a song's true beats.
Usage: score_live_jack.py SONG.flac EVENTS.jsonl PLAY.log LIVE.log NAME -> one table row."""
import json
import re
import sys

import mir_eval
import numpy as np

song, events, play_log, live_log, name = sys.argv[1:6]
ref = np.loadtxt(song[:-5] + ".beats", ndmin=2)[:, 0]
ref = ref[ref < 60.0]
play = open(play_log).read()
m = re.search(r"first_frame (\d+) rate (\d+)", play)
live = open(live_log).read()
x = re.search(r"(\d+) xruns \(([0-9.]+) ms of input missed", live)
xruns, missed = (x.group(1), x.group(2)) if x else ("?", "?")
if not m:
    print(f"{name:<44} {'-':>5} {'-':>7} {'-':>6} {'-':>8} {'-':>7} {xruns:>6} {missed:>9}  (no first frame: {play.strip()[-80:]})")
    sys.exit(0)
first, rate = int(m.group(1)), int(m.group(2))
beats = []
for line in open(events):
    e = json.loads(line)
    if e["type"] == "beat":
        beats.append((e["frame"] - first) / rate)
beats = np.array(sorted(beats))
est = beats[(beats >= 5.0) & (beats < 60.0)]
F = mir_eval.beat.f_measure(mir_eval.beat.trim_beats(ref), mir_eval.beat.trim_beats(beats[beats < 60.0]))


def nearest(t):
    i = np.searchsorted(ref, t)
    cands = [ref[j] for j in (i - 1, i) if 0 <= j < len(ref)]
    d = min(cands, key=lambda r: abs(r - t)) - t if cands else 1e9
    # The local period: the true beats around t.
    j = min(max(i, 1), len(ref) - 1)
    return abs(d), ref[j] - ref[j - 1]


dist = [nearest(t) for t in est]
within = np.array([d <= 0.07 for d, _ in dist])
off = np.array([d > 0.25 * p for d, p in dist])
lock = None
for i in range(len(est) - 3):
    if within[i:i + 4].all():
        lock = i
        break
run = best = 0
if lock is not None:
    for o in off[lock:]:
        run = run + 1 if o else 0
        best = max(best, run)
frac = within.mean() if len(est) else 0.0
lock_s = f"{est[lock]:.1f}" if lock is not None else "never"
print(f"{name:<44} {len(est):>5} {frac:>7.3f} {F:>6.3f} {lock_s:>8} {best:>7} {xruns:>6} {missed:>9}")
