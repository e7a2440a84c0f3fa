#!/usr/bin/python3
"""Track changes as a DJ makes them, for bench/track_changes.sh.

make DATA_AUDIO_DIR OUT_DIR FADE_S: each reference clip followed by the next one (clips sorted by name, the
last followed by the first), as one 44.1-kHz mono WAV per pair: a hard cut at FADE_S 0, else an
equal-power crossfade of FADE_S seconds (tempi not matched: the overlap is two songs at once, as when a
DJ mixes songs of different tempi). Beside each PAIR.wav: PAIR.beats, the second song's true beats on
the pair's clock, and PAIR.change, when the change is over (the cut, or the end of the fade).

score OUT_DIR EST_DIR ALONE_DIR: per pair, the relock (seconds from the second song's first true beat
after the change to the first of 4 estimated beats in a row within 70 ms of true ones: score_dir.py's
lock-in, started at the change) against the same song's lock-in alone (ALONE_DIR/SONG.beats, scored from
its first true beat); medians and the share of changes relocked within 5 and 10 s; --per-pair adds a
line per pair."""
import glob
import os
import subprocess
import sys

import numpy as np
from scipy.io import wavfile

from score_dir import load, lock_in

RATE = 44100


def decode(path):
    raw = subprocess.run(["ffmpeg", "-v", "quiet", "-i", path, "-ac", "1", "-ar", str(RATE), "-f", "f32le", "-"],
                         capture_output=True, check=True).stdout
    return np.frombuffer(raw, dtype=np.float32)


def beats(path):
    """The beat times of a beats file (score_dir.py's reader); none for a tracker that wrote no file."""
    return load(path)[0] if os.path.exists(path) else np.array([])


def clips(data):
    return sorted(f for f in glob.glob(os.path.join(data, "*", "*.flac")) if "/peers/" not in f)


def name_of(path):
    return os.path.basename(path)[:-5]


def make(data, out, fade_s):
    os.makedirs(out, exist_ok=True)
    cs = clips(data)
    for i, a in enumerate(cs):
        b = cs[(i + 1) % len(cs)]
        xa, xb = decode(a), decode(b)
        nf = min(int(fade_s * RATE), len(xa), len(xb))
        start = len(xa) - nf
        y = np.zeros(start + len(xb), dtype=np.float32)
        ga = np.ones(len(xa), dtype=np.float32)
        gb = np.ones(len(xb), dtype=np.float32)
        if nf:
            ga[start:] = np.cos(np.linspace(0, np.pi / 2, nf))
            gb[:nf] = np.sin(np.linspace(0, np.pi / 2, nf))
        y[:len(xa)] += xa * ga
        y[start:] += xb * gb
        pair = f"{i:02d}_{name_of(a)}__{name_of(b)}"
        tmp = os.path.join(out, pair + ".tmp.wav")
        wavfile.write(tmp, RATE, (np.clip(y, -1, 1) * 32767).astype(np.int16))
        os.replace(tmp, os.path.join(out, pair + ".wav"))
        with open(os.path.join(out, pair + ".beats"), "w") as f:
            for t in beats(b[:-5] + ".beats"):
                f.write(f"{t + start / RATE:.6f}\n")
        with open(os.path.join(out, pair + ".change"), "w") as f:
            f.write(f"{len(xa) / RATE:.6f}\n")
        with open(os.path.join(out, pair + ".second"), "w") as f:
            f.write(name_of(b) + "\n")


def lock_from(ref, est, t0):
    """score_dir.py's lock-in, from the first true beat at or after t0."""
    return lock_in(ref[ref >= t0], est[est >= t0 - 0.07])


def score(out, est_dir, alone_dir, data, per_pair=False):
    truth = {name_of(c): beats(c[:-5] + ".beats") for c in clips(data)}
    relock, alone, extra = [], [], []
    for path in sorted(glob.glob(os.path.join(out, "*.change"))):
        pair = os.path.basename(path)[:-7]
        change = float(open(path).read())
        second = open(os.path.join(out, pair + ".second")).read().strip()
        r = lock_from(beats(os.path.join(out, pair + ".beats")), beats(os.path.join(est_dir, pair + ".beats")), change)
        a = lock_from(truth[second], beats(os.path.join(alone_dir, second + ".beats")), 0.0)
        if per_pair:
            print(f"{pair:70s} relock {r:5.1f} s  alone {a:5.1f} s")
        relock.append(r)
        alone.append(a)
        extra.append(r - a)
    relock, alone, extra = (np.array(v) for v in (relock, alone, extra))
    never = np.isnan(relock)
    r = np.where(never, np.inf, relock)  # never relocked counts as later than any time
    print(f"{len(relock)} changes: relock median {np.median(r):.1f} s (the same songs alone: lock-in median "
          f"{np.nanmedian(alone):.1f} s); {np.sum(extra > 1)} changes relock more than 1 s later than the song alone locks in, "
          f"by a median {np.median(extra[extra > 1]) if np.any(extra > 1) else 0:.1f} s; relocked within 5 s {np.mean(r <= 5):.0%}, "
          f"within 10 s {np.mean(r <= 10):.0%}, never {np.mean(never):.0%}")


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "make":
        make(sys.argv[2], sys.argv[3], float(sys.argv[4]))
    elif len(sys.argv) in (6, 7) and sys.argv[1] == "score":
        score(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], per_pair=sys.argv[-1] == "--per-pair")
    else:
        sys.exit(__doc__)
