#!/usr/bin/python3
"""Pairwise structure scores: "bar i repeats bar j" from X.bars (same label_pitched) against d2m's segments
(same segment label and same bar offset within the segment). Usage: score_structure.py X.bars ANALYSIS.json
-> prints "precision recall F" (pairs of bars; F = 0 when either side has no pairs)."""
import bisect
import json
import sys

bars = []
for line in open(sys.argv[1]):
    if line.startswith("#") or not line.strip():
        continue
    cols = line.split()
    bars.append((float(cols[1]), cols[3]))
segments = json.load(open(sys.argv[2]))["segments"]
starts = [s["start_s"] for s in segments]


def estimate(t):
    k = max(0, bisect.bisect_right(starts, t + 1e-3) - 1)
    seg = segments[k]
    offset = sum(1 for b, _ in bars if seg["start_s"] - 1e-3 <= b < t - 1e-3)
    return f'{seg["label"]}.{offset}'


est = [estimate(t) for t, _ in bars]
ref = [label for _, label in bars]
tp = fp = fn = 0
for i in range(len(bars)):
    for j in range(i):
        r, e = ref[i] == ref[j], est[i] == est[j]
        tp += r and e
        fp += e and not r
        fn += r and not e
p = tp / (tp + fp) if tp + fp else 0.0
r = tp / (tp + fn) if tp + fn else 0.0
f = 2 * p * r / (p + r) if p + r else 0.0
print(f"{p:.3f} {r:.3f} {f:.3f}")
