#!/usr/bin/python3
"""Structure on the rendered clips, d2m beside two standard baselines run on the same beat-synchronous
frames (bench/beat_features writes them): Foote's checkerboard novelty on a chroma self-similarity
matrix, its segments labelled by their mean chroma (Foote 2000), and a plain chroma repeat search along
the time-lag matrix (as in Bartsch & Wakefield 2001, Goto 2003). Each method's one parameter (d2m's
sections have none; its bar repeats, the bound on their cut) is chosen by leave-one-clip-out
cross-validation over its grid, pooled over every set given (rendered MIDI songs, recorded songs whose
truth is a guitar chart's repeated bars), on the sum of the two F's; the held-out clip's scores are
the ones reported, per set.
Usage: structure_accuracy.py FEATURES_DIR TRUTH_DIR...  (d2m's shipped bound: SHIPPED below)"""
import glob
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from score_structure import estimated_labels, read_truth, scores  # noqa: E402


def chroma(features):
    x = np.asarray(features, dtype=float)
    c = np.zeros((len(x), 12))
    for k in range(x.shape[1]):
        c[:, k % 12] += x[:, k]
    n = np.linalg.norm(c, axis=1, keepdims=True)
    n[n == 0] = 1
    return c / n


def bar_starts(j):
    n = len(j["features"])
    starts = [k for k in range(n) if j["beat_in_bar"][k] == 1]
    return starts if starts and starts[0] == 0 else [0] + starts


def beat_time(j, k):
    return 0.0 if k == 0 else j["beats"][k]


def foote(j, threshold):
    """Novelty from a Gaussian-tapered checkerboard of 4 bars a side; boundaries at its peaks over a
    moving mean; a segment takes the label of the nearest earlier one whose mean chroma is within
    `threshold` cosine distance."""
    c = chroma(j["features"])
    s = c @ c.T
    n = len(s)
    half = 4 * max(2, j["meter"] or 4)
    g = np.exp(-0.5 * (np.arange(-half, half) + 0.5) ** 2 / (0.5 * half) ** 2)
    kernel = np.outer(g, g) * np.outer(np.sign(np.arange(-half, half) + 0.5), np.sign(np.arange(-half, half) + 0.5))
    pad = np.pad(s, half, mode="constant")
    novelty = np.array([(pad[i:i + 2 * half, i:i + 2 * half] * -kernel).sum() for i in range(n)])
    mean = np.convolve(novelty, np.ones(2 * half) / (2 * half), mode="same")
    cuts = [0] + [i for i in range(1, n - 1) if novelty[i] > mean[i] and novelty[i] == novelty[max(0, i - half // 2):i + half // 2 + 1].max()] + [n]
    segs = [(a, b) for a, b in zip(cuts, cuts[1:]) if b > a]
    labels, means = [], []
    for a, b in segs:
        m = c[a:b].mean(axis=0)
        m /= np.linalg.norm(m) or 1
        d = [1 - m @ e for e in means]
        k = int(np.argmin(d)) if d else -1
        labels.append(labels[k] if k >= 0 and d[k] <= threshold else len(set(labels)))
        means.append(m)
    return {"beats": j["beats"], "segments": [{"start_s": beat_time(j, a), "label": str(l)} for (a, _), l in zip(segs, labels)]}


def chroma_repeats(j, quantile):
    """Time-lag matrix of the chroma SSM, averaged over a bar along time; a beat repeats the beat `lag`
    earlier at its best lag of at least a bar when that value is above `quantile` of all of them. Bars
    take the label of their first beat's repeat chain."""
    c = chroma(j["features"])
    n = len(c)
    meter = max(2, j["meter"] or 4)
    s = c @ c.T
    lag = np.zeros((n, n))
    for l in range(meter, n):
        d = np.diagonal(s, -l)  # s[i, i - l] for i = l ..
        lag[l:, l] = np.convolve(d, np.ones(meter) / meter, mode="same")[: len(d)]
    vals = lag[np.tril_indices(n, -meter)]
    thr = np.quantile(vals, quantile) if len(vals) else np.inf
    parent = list(range(n))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for i in range(meter, n):
        l = meter + int(np.argmax(lag[i, meter:i + 1]))
        if lag[i, l] > thr:
            parent[find(i)] = find(i - l)
    return {"beats": j["beats"], "bars": [{"start_s": beat_time(j, b), "label": find(b)} for b in bar_starts(j)]}


SHIPPED = "0.4"  # kBarRepeatMaxCut in offline/music/bar_structure.hpp


def d2m_bars(j, max_cut):
    return {"beats": j["beats"], "bars": j["bars_by_max_cut"][max_cut]}


def d2m_sections(j, _):
    return {"beats": j["beats"], "segments": j["segments"]}


METHODS = {
    "d2m bars": (d2m_bars, ["0.3", "0.4", "0.5", "0.7", "1.0"]),
    "d2m sections": (d2m_sections, [None]),
    "chroma repeats": (chroma_repeats, [0.8, 0.9, 0.95, 0.98, 0.99, 0.995, 0.998]),
    "Foote novelty": (foote, [0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2]),
}


def score_table(feature_dir, truth_dirs):
    """method -> parameter -> (truth dir, clip) -> (P, R, F, bar F), for the clips with features."""
    clips, table = [], {}
    for truth_dir in truth_dirs:
        for path in sorted(glob.glob(os.path.join(truth_dir, "*.bars"))):
            clip = os.path.basename(path)[:-5]
            if not os.path.exists(os.path.join(feature_dir, clip + ".json")):
                continue
            clips.append((truth_dir, clip))
            j = json.load(open(os.path.join(feature_dir, clip + ".json")))
            truth = read_truth(path)
            ref = [label for _, label in truth]
            times = [t for t, _ in truth]
            for name, (method, grid) in METHODS.items():
                for param in grid:
                    table.setdefault(name, {}).setdefault(param, {})[truth_dir, clip] = scores(ref, estimated_labels(method(j, param), times))
    return clips, table


def best_parameter(by_param, leave_out):
    # The first of the grid wins a tie.
    return max(by_param, key=lambda p: sum(v[2] + v[3] for c, v in by_param[p].items() if c != leave_out))


def main():
    truth_dirs = sys.argv[2:]
    clips, table = score_table(sys.argv[1], truth_dirs)
    chosen = {(name, c): (best_parameter(by_param, c), by_param[best_parameter(by_param, c)][c]) for name, by_param in table.items() for c in clips}
    print("pairwise F and per-bar F; each method's parameter chosen without the clip (leave-one-clip-out over all sets)")
    for truth_dir in truth_dirs:
        in_set = [c for c in clips if c[0] == truth_dir]
        print()
        print("%-30s" % os.path.basename(os.path.normpath(truth_dir)) + "".join("%18s" % name for name in METHODS))
        for c in in_set:
            print("%-30s" % c[1] + "".join("     %.3f  %.3f " % chosen[name, c][1][2:] for name in METHODS))
        means = {name: np.mean([chosen[name, c][1] for c in in_set], axis=0) for name in METHODS}
        print("%-30s" % "mean" + "".join("     %.3f  %.3f " % tuple(means[name][2:]) for name in METHODS))
        for name in METHODS:
            print(f"  {name}: mean P {means[name][0]:.3f} R {means[name][1]:.3f}")
    print()
    for name in METHODS:
        print(f"{name}: parameter chosen in the folds: {', '.join(sorted({str(chosen[name, c][0]) for c in clips}))}")
    for truth_dir in truth_dirs:
        shipped = np.mean([table["d2m bars"][SHIPPED][c] for c in clips if c[0] == truth_dir], axis=0)
        print(f"d2m bars at the shipped bound {SHIPPED} on {os.path.basename(os.path.normpath(truth_dir))}: pairwise F {shipped[2]:.3f}, per-bar F {shipped[3]:.3f}")


if __name__ == "__main__":
    main()
