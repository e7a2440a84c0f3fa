#!/usr/bin/python3
"""The live engine's headline figure for one song: beat-locked keyframes (from d2m live --events) against the
ground-truth beats, after lock-in, and the live beat events scored by mir_eval.
Usage: score_alignment.py REFERENCE.beats EVENTS.jsonl [POOL_PREFIX]
With POOL_PREFIX, the keyframe errors (ms) and the true beats' coverage (0/1) are appended, one a line, to
POOL_PREFIX.err and POOL_PREFIX.cov, for figures pooled over songs.
Prints: n_locked median_ms p90_ms coverage lockin_s online_F relock_beats
 - errors: |keyframe - nearest true beat| of beat-locked keyframes after 5 s (the mir_eval convention)
 - coverage: share of true beats after 5 s with a beat-locked keyframe within +-50 ms
 - lock-in: first beat event within 70 ms of a true beat that starts a run of 4 such events (seconds after the
   first true beat)
 - relock: after the largest tempo change in the ground truth (>8 % between consecutive beat intervals over
   4 beats), how many true beats pass before a beat-locked keyframe is within 50 ms again; -1 when no change."""
import json
import sys

import mir_eval
import numpy as np

ref = np.array([float(l.split()[0]) for l in open(sys.argv[1]) if l.strip() and not l.startswith("#")])
ev = [json.loads(l) for l in open(sys.argv[2]) if l.strip()]
kf = np.array([e["t"] for e in ev if e["type"] == "keyframe" and e.get("beat_locked")])
beats = np.array([e["t"] for e in ev if e["type"] == "beat"])


def nearest(x, arr):
    if len(arr) == 0:
        return np.full(len(x), 1e9)
    i = np.clip(np.searchsorted(arr, x), 1, len(arr) - 1)
    return np.minimum(np.abs(arr[i - 1] - x), np.abs(arr[i] - x))


late = kf[kf >= 5.0]
err = nearest(late, ref) * 1000 if len(late) else np.array([1e9])
ref_late = ref[ref >= 5.0]
coverage = float(np.mean(nearest(ref_late, kf) <= 0.050)) if len(ref_late) else 0.0
ok = nearest(beats, ref) <= 0.070
lockin = -1.0
for i in range(len(beats) - 3):
    if ok[i:i + 4].all():
        lockin = beats[i] - ref[0]
        break
f = mir_eval.beat.f_measure(mir_eval.beat.trim_beats(ref), mir_eval.beat.trim_beats(beats))
relock = -1
if len(ref) > 10:
    ibi = np.diff(ref)
    change = np.abs(np.log(ibi[4:] / ibi[:-4]))
    j = int(np.argmax(change))
    if change[j] > np.log(1.08):
        start = j + 4
        hit = nearest(ref[start:], kf) <= 0.050
        relock = int(np.argmax(hit)) if hit.any() else len(hit)
if len(sys.argv) > 3:
    with open(sys.argv[3] + ".err", "a") as out:
        out.writelines(f"{e:.2f}\n" for e in (nearest(late, ref) * 1000 if len(late) else []))
    with open(sys.argv[3] + ".cov", "a") as out:
        out.writelines(f"{int(c)}\n" for c in (nearest(ref_late, kf) <= 0.050))
print(f"{len(late)} {np.median(err):.1f} {np.percentile(err, 90):.1f} {coverage:.3f} {lockin:.2f} {f:.3f} {relock}")
