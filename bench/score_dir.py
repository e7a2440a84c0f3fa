#!/usr/bin/python3
"""Scores a folder of beat files against the reference clips with mir_eval, in one process.
Usage: score_dir.py DATA_AUDIO_DIR EST_DIR [--per-clip] [--by-meter] [--folder NAME]
EST_DIR/X.beats has `time` or `time<TAB>beat_in_bar` lines; EST_DIR/X.levels, if present, the number of
metrical-level changes the tracker made. Prints per-clip rows (with --per-clip) and the means: beat F, CMLt,
AMLt; off-beat share (estimated beats half a period from the nearest true beat); downbeat F (when positions
are given) and whether the meter (most common bar length) matches the reference's; lock-in (seconds from the
first true beat to the first of 4 estimated beats in a row within 70 ms of true ones; median over clips);
and the median number of level changes. --by-meter adds the means over the clips of each reference meter,
or of each time signature where a reference clip has one in X.meter beside X.beats (the generated songs:
their beats files count 6/8 in two beats a bar)."""
import collections
import glob
import os
import sys

import mir_eval
import numpy as np


def load(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    t = np.array([float(r[0]) for r in rows]) if rows else np.array([])
    p = np.array([int(r[1]) if len(r) > 1 else 0 for r in rows], dtype=int) if rows else np.array([], dtype=int)
    return t, p


def meter_of(pos):
    bars = collections.Counter()
    run = 0
    for p in pos:
        if p == 1 and run:
            bars[run] += 1
            run = 0
        run += 1 if p else 0
    return bars.most_common(1)[0][0] if bars else 0


def offbeat_share(ref, est):
    if len(ref) < 2 or len(est) == 0:
        return 0.0
    n = 0
    for e in est:
        i = np.searchsorted(ref, e)
        if i <= 0 or i >= len(ref):
            continue
        period = ref[i] - ref[i - 1]
        phase = (e - ref[i - 1]) / period
        n += abs(phase - 0.5) < 0.125
    return n / len(est)


def lock_in(ref, est):
    if len(ref) == 0:
        return float("nan")
    ok = [np.min(np.abs(ref - e)) <= 0.07 for e in est]
    for i in range(len(est) - 3):
        if all(ok[i:i + 4]):
            return max(0.0, est[i] - ref[0])
    return float("nan")


def main():
    data, est_dir = sys.argv[1], sys.argv[2]
    per_clip = "--per-clip" in sys.argv
    rows, meters = [], []
    folder = sys.argv[sys.argv.index("--folder") + 1] if "--folder" in sys.argv else "*"
    for ref_path in sorted(glob.glob(os.path.join(data, folder, "*.beats"))):
        name = os.path.basename(ref_path)[:-6]
        est_path = os.path.join(est_dir, name + ".beats")
        if not os.path.exists(est_path):
            continue
        rt, rp = load(ref_path)
        et, ep = load(est_path)
        ref = mir_eval.beat.trim_beats(rt)
        est = mir_eval.beat.trim_beats(et)
        f = mir_eval.beat.f_measure(ref, est)
        _, cmlt, _, amlt = mir_eval.beat.continuity(ref, est)
        off = offbeat_share(ref, est)
        df, mok = float("nan"), float("nan")
        if ep.size and ep.max() > 0:
            rd = mir_eval.beat.trim_beats(rt[rp == 1])
            ed = mir_eval.beat.trim_beats(et[ep == 1])
            df = mir_eval.beat.f_measure(rd, ed)
            mok = float(meter_of(ep) == meter_of(rp))
        lock = lock_in(rt, et)
        lv_path = os.path.join(est_dir, name + ".levels")
        levels = float(open(lv_path).read().strip() or "nan") if os.path.exists(lv_path) else float("nan")
        rows.append((name, f, cmlt, amlt, off, df, mok, lock, levels))
        sig_path = ref_path[:-6] + ".meter"
        meters.append(open(sig_path).read().strip() if os.path.exists(sig_path) else str(meter_of(rp)))
        if per_clip:
            print(f"{name:45s} F {f:.3f} CMLt {cmlt:.3f} AMLt {amlt:.3f} off {off:.3f} down {df:.3f} meter {mok:.0f} "
                  f"({meter_of(ep)}/{meter_of(rp)}) lockin {lock:.2f} levels {levels:.0f}")
    a = np.array([r[1:] for r in rows], dtype=float)
    with np.errstate(all="ignore"):
        m = np.nanmean(a, axis=0) if len(a) else np.full(8, np.nan)
        med_lock = np.nanmedian(a[:, 6]) if len(a) else float("nan")
        med_levels = np.nanmedian(a[:, 7]) if len(a) and not np.all(np.isnan(a[:, 7])) else float("nan")
    print(f"mean over {len(rows)} clips: F {m[0]:.3f} CMLt {m[1]:.3f} AMLt {m[2]:.3f} off-beat {m[3]:.3f} downbeat F {m[4]:.3f} "
          f"meter {m[5]:.3f} lock-in median {med_lock:.2f} s level changes median {med_levels:.0f}")
    if "--by-meter" in sys.argv:
        for meter in sorted(set(meters)):
            b = a[[i for i, x in enumerate(meters) if x == meter]]
            with np.errstate(all="ignore"):
                bm = np.nanmean(b, axis=0)
            print(f"  reference meter {meter}: {len(b)} clips, F {bm[0]:.3f} AMLt {bm[2]:.3f} off-beat {bm[3]:.3f} "
                  f"downbeat F {bm[4]:.3f} meter {bm[5]:.3f}")


if __name__ == "__main__":
    main()
