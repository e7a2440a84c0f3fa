#!/usr/bin/python3
"""Structure scores against X.bars (bars with the same label_pitched have identical MIDI notes):
pairwise "bar i repeats bar j" precision, recall and F, and per bar "this bar repeats an earlier bar" F.
The estimate labels each true bar by the estimated bar (ANALYSIS.json "bars", else "segments") holding
its start, and by how many beats into that bar or segment it starts, so an estimate whose bars are
longer or shifted is scored on what it says about each true bar.
Usage: score_structure.py X.bars ANALYSIS.json -> prints "P R F bar_F" (0 when a side has no pairs)."""
import bisect
import json
import sys


def read_truth(path):
    bars = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        cols = line.split()
        bars.append((float(cols[1]), cols[3]))
    return bars


def estimated_labels(analysis, times):
    beats = analysis.get("beats", [])
    if analysis.get("bars"):
        units = [(b["start_s"], str(b["label"])) for b in analysis["bars"]]
    else:
        units = [(s["start_s"], s["label"]) for s in analysis["segments"]]
    starts = [u[0] for u in units]
    out = []
    for t in times:
        k = max(0, bisect.bisect_right(starts, t + 0.03) - 1)
        offset = bisect.bisect_right(beats, t + 0.03) - bisect.bisect_right(beats, starts[k] + 0.03)
        out.append(f"{units[k][1]}.{offset}")
    return out


def f_measure(tp, fp, fn):
    p = tp / (tp + fp) if tp + fp else 0.0
    r = tp / (tp + fn) if tp + fn else 0.0
    return p, r, (2 * p * r / (p + r) if p + r else 0.0)


def scores(ref, est):
    tp = fp = fn = 0
    for i in range(len(ref)):
        for j in range(i):
            r, e = ref[i] == ref[j], est[i] == est[j]
            tp += r and e
            fp += e and not r
            fn += r and not e
    p, r, f = f_measure(tp, fp, fn)
    ref_rep = [ref[i] in ref[:i] for i in range(len(ref))]
    est_rep = [est[i] in est[:i] for i in range(len(est))]
    bar_f = f_measure(sum(a and b for a, b in zip(ref_rep, est_rep)), sum(b and not a for a, b in zip(ref_rep, est_rep)),
                      sum(a and not b for a, b in zip(ref_rep, est_rep)))[2]
    return p, r, f, bar_f


if __name__ == "__main__":
    truth = read_truth(sys.argv[1])
    est = estimated_labels(json.load(open(sys.argv[2])), [t for t, _ in truth])
    print("%.3f %.3f %.3f %.3f" % scores([label for _, label in truth], est))
