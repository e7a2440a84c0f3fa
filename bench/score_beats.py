#!/usr/bin/python3
"""Scores beat files against ground truth with mir_eval (F-measure +-70 ms, CMLt, AMLt; beats in the
first 5 s ignored). Usage: score_beats.py REFERENCE.beats ESTIMATE.txt -> prints "F CMLt AMLt"."""
import sys

import mir_eval
import numpy as np


def load(path, first_column=True):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return np.array([float(r[0]) for r in rows]) if rows else np.array([])


ref = mir_eval.beat.trim_beats(load(sys.argv[1]))
est = mir_eval.beat.trim_beats(load(sys.argv[2]))
f = mir_eval.beat.f_measure(ref, est)
_, cmlt, _, amlt = mir_eval.beat.continuity(ref, est)
print(f"{f:.3f} {cmlt:.3f} {amlt:.3f}")
