#!/usr/bin/python3
"""Makes the generated-song part of the beat tracker's training corpus: scripts/make_training_music.py's MMA
arrangements (exact beats and bars), each rendered with one of four General MIDI soundfonts for timbre
variety, then checked like the MIDI part: a song whose onsets do not fall on its beats is dropped and said so.

In OUT: X.wav, X.beats, X.meter, X.soundfont (and X.mma / X.mid, the chart and its MIDI, for provenance) from
make_training_music.py; ALIGNMENT.tsv (every song's check), DROPPED.tsv, LICENSES.tsv, SUMMARY.json and, last,
`.complete`. Built in OUT.partial and renamed to OUT when whole.

Usage: make_mma_corpus.py [OUT] [--songs N] [--seed S] [--jobs J] [--replace]
"""
import argparse
import concurrent.futures
import glob
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import scipy.io.wavfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import alignment  # noqa: E402
import make_midi_corpus  # noqa: E402  (its soundfonts and their licences)


def check(args):
    wav, bias = args
    sr, x = scipy.io.wavfile.read(wav)
    assert sr == alignment.SR
    x = x.astype(np.float32) / 32768.0
    if x.ndim == 2:
        x = x.mean(axis=1)
    beats = [float(line.split("\t")[0]) for line in open(wav[:-4] + ".beats")]
    al = alignment.check(x, beats, seed=len(beats), bias_s=bias)
    return wav, len(x) / sr, beats, al


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", nargs="?", default="/work/corpus/mma")
    ap.add_argument("--songs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--replace", action="store_true", help="replace OUT if it exists")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    if os.path.exists(out) and not a.replace:
        sys.exit(f"make_mma_corpus: {out} exists (pass --replace)")
    os.nice(max(0, 15 - os.nice(0)))
    t0, c0 = time.time(), os.times()
    partial = out + ".partial"
    shutil.rmtree(partial, ignore_errors=True)
    fonts = {path: (name, pkg, lic) for name, (path, pkg, lic) in make_midi_corpus.SOUNDFONTS.items()}
    subprocess.run(["/usr/bin/python3", os.path.join(HERE, "..", "make_training_music.py"), partial,
                    "--songs", str(a.songs), "--seed", str(a.seed), "--jobs", str(a.jobs),
                    "--soundfonts", *sorted(fonts)], check=True)
    bias = alignment.detector_bias_s()
    wavs = sorted(glob.glob(os.path.join(partial, "*.wav")))
    rows, dropped, kept = [], [], []
    with concurrent.futures.ProcessPoolExecutor(a.jobs) as ex:
        for wav, dur, beats, al in ex.map(check, [(w, bias) for w in wavs]):
            name = os.path.basename(wav)[:-4]
            font = open(wav[:-4] + ".soundfont").read().strip()
            meter = open(wav[:-4] + ".meter").read().strip()
            ok = alignment.passes(al)
            rows.append((name, fonts[font][0], meter, dur, beats[-1], al, ok))
            if ok:
                kept.append(rows[-1])
            else:
                dropped.append((name, fonts[font][0], "alignment: " + alignment.describe(al)))
                for ext in (".wav", ".beats", ".meter", ".soundfont"):
                    os.remove(wav[:-4] + ext)
    with open(os.path.join(partial, "ALIGNMENT.tsv"), "w") as f:
        f.write("song\tsoundfont\tmeter\tduration_s\tlast_beat_s\tlag_ms\tstrength_ratio\thit_beats\thit_random\tkept\n")
        for name, font, meter, dur, last, al, ok in rows:
            f.write(f"{name}\t{font}\t{meter}\t{dur:.2f}\t{last:.2f}\t{1000 * al['lag_s']:.1f}\t"
                    f"{al['strength_ratio']:.3f}\t{al['hit_beats']:.3f}\t{al['hit_random']:.3f}\t{int(ok)}\n")
    with open(os.path.join(partial, "DROPPED.tsv"), "w") as f:
        f.write("song\tsoundfont\treason\n")
        f.writelines("\t".join(r) + "\n" for r in dropped)
    with open(os.path.join(partial, "LICENSES.tsv"), "w") as f:
        f.write("clip\tpackage\tfile\tlicence\tsoundfont\tsoundfont_package\tsoundfont_licence\n")
        for name, font, *_ in kept:
            path, pkg, lic = make_midi_corpus.SOUNDFONTS[font]
            groove = name.split("_", 1)[1]
            f.write(f"{name}\tmma\t/usr/share/mma/lib/stdlib/{groove}.mma (grooves; chart generated)\tGPL-2+ (Files: *)"
                    f"\t{os.path.basename(path)}\t{pkg}\t{lic}\n")
    c1 = os.times()
    durs = [r[3] for r in kept]
    summary = {
        "songs": len(kept), "dropped": len(dropped), "hours": round(sum(durs) / 3600, 3),
        "duration_s": {"min": round(min(durs), 1), "median": round(float(np.median(durs)), 1), "max": round(max(durs), 1)},
        "music_s_median": round(float(np.median([r[4] for r in kept])), 1),
        "by_soundfont": {f: {"songs": sum(r[1] == f for r in kept),
                             "lag_ms_median": round(1000 * float(np.median([r[5]["lag_s"] for r in kept if r[1] == f])), 1)}
                         for f in sorted({r[1] for r in kept})},
        "by_meter": {m: sum(r[2] == m for r in kept) for m in sorted({r[2] for r in kept})},
        "detector_bias_ms": round(1000 * bias, 1), "seed": a.seed,
        "wall_s": round(time.time() - t0, 1),
        "cpu_s": round(c1.user + c1.system + c1.children_user + c1.children_system
                       - c0.user - c0.system - c0.children_user - c0.children_system, 1),
    }
    with open(os.path.join(partial, "SUMMARY.json"), "w") as f:
        json.dump(summary, f, indent=1)
    open(os.path.join(partial, ".complete"), "w").write(json.dumps(summary) + "\n")
    if os.path.exists(out):
        shutil.rmtree(out)
    os.replace(partial, out)
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
