#!/usr/bin/python3
"""Makes annotated training music for the beat tracker's rhythm model from Debian packages alone: chord
charts in many meters and styles, arranged by MMA (Musical MIDI Accompaniment, Debian `mma`: its groove
library has waltzes, 6/8 marches and ballads in 2, rock, swing, latin, reggae, folk, ...) and rendered with
FluidSynth and the FluidR3 GM soundfont (`fluidsynth`, `fluid-soundfont-gm`).

Each song X gets X.wav, X.beats (`time<TAB>position in bar`, exact: MMA plays on a fixed tempo grid from
time 0) and X.meter (its time signature: 3/4, 4/4 or 6/8). Deterministic for a seed. Nothing here is
committed: it is made where it is needed.

--soundfonts renders each song with one of the given soundfonts (a seeded draw of its own, so that the songs
themselves are those of the same seed without it) for timbre variety, and says which in X.soundfont.
Without it, FluidR3 renders everything and the output is what it always was.

Usage: make_training_music.py OUT_DIR [--songs N] [--seed S] [--jobs J] [--soundfonts SF2 [SF2 ...]]
"""
import argparse
import concurrent.futures
import glob
import os
import random
import re
import subprocess

STDLIB = "/usr/share/mma/lib/stdlib"
SOUNDFONT = "/usr/share/sounds/sf2/FluidR3_GM.sf2"
SKIP = re.compile(r"intro|end|fill|metronome|break|sus\d|count", re.I)

PROGRESSIONS = [
    ["I", "IV", "V", "I"], ["I", "vi", "IV", "V"], ["ii", "V", "I", "I"], ["I", "V", "vi", "IV"],
    ["vi", "IV", "I", "V"], ["I", "I", "IV", "IV", "I", "I", "V", "V"], ["I", "bVII", "IV", "I"],
    ["I", "iii", "IV", "V"], ["i", "bVI", "bIII", "bVII"], ["i", "iv", "V", "i"],
    ["I", "I", "I", "I", "IV", "IV", "I", "I", "V", "IV", "I", "V"],  # 12-bar blues
]
KEYS = ["C", "Db", "D", "Eb", "E", "F", "Gb", "G", "Ab", "A", "Bb", "B"]
STEPS = {"I": 0, "ii": 2, "iii": 4, "IV": 5, "V": 7, "vi": 9, "bVII": 10, "i": 0, "iv": 5, "bVI": 8, "bIII": 3}


def chord(key, degree, seventh):
    root = KEYS[(KEYS.index(key) + STEPS[degree]) % 12]
    minor = degree in ("ii", "iii", "vi", "i", "iv")
    if degree == "V" and seventh:
        return root + "7"
    return root + ("m" if minor else "") + ("7" if seventh and minor else "")


def grooves():
    """(file, felt beats per bar, MMA beats per felt beat, [groove names]) for every stdlib groove file in
    2, 3 or 4, and in 6 (six eighths: 6/8 felt in 2, a beat every three)."""
    out = []
    for path in sorted(glob.glob(os.path.join(STDLIB, "*.mma"))):
        text = open(path, errors="replace").read()
        m = re.search(r"^Time\s+(\d+)", text, re.M)
        if not m or int(m.group(1)) not in (2, 3, 4, 6):
            continue
        names = [g for g in re.findall(r"^DefGroove\s+(\S+)", text, re.M) if not SKIP.search(g)]
        n = int(m.group(1))
        # The time signature: six eighths are 6/8; a groove in 2 says which (the library's one, 68march,
        # is 6/8 counted in two); others are in quarters (some files' Timesig lines disagree with their
        # Time, which is what MMA plays).
        sig = re.search(r"^Timesig\s+(\d+)\s*/?\s*(\d+)", text, re.M)
        signature = "6/8" if n == 6 else f"{sig.group(1)}/{sig.group(2)}" if n == 2 and sig else f"{n}/4"
        if names:
            out.append((path, 2, 3, names, signature) if n == 6 else (path, n, 1, names, signature))
    return out


def make(job):
    (out_dir, name, groove_names, beats_per_bar, sub, tempo, key, progression, bars, seventh, seed, signature,
     soundfont, say_soundfont) = job
    mma_path = os.path.join(out_dir, name + ".mma")
    # MMA humanises (random velocities and timing, where a groove asks for them) from an unseeded
    # generator unless told a seed: without one, the same chart renders differently on every run.
    lines = [f"RndSeed {seed}", f"Tempo {tempo * sub}", f"Groove {groove_names[0]}"]
    for b in range(bars):
        if b % 8 == 0 and b:
            lines.append(f"Groove {groove_names[(b // 8) % len(groove_names)]}")
        lines.append(f"{b + 1} {chord(key, progression[b % len(progression)], seventh)}")
    open(mma_path, "w").write("\n".join(lines) + "\n")
    mid = os.path.join(out_dir, name + ".mid")
    wav = os.path.join(out_dir, name + ".wav")
    subprocess.run(["mma", "-f", mid, mma_path], check=True, capture_output=True)
    subprocess.run(["fluidsynth", "-ni", "-q", "-F", wav + ".tmp", "-T", "wav", "-r", "44100", soundfont, mid],
                   check=True, capture_output=True)
    os.replace(wav + ".tmp", wav)
    with open(os.path.join(out_dir, name + ".beats"), "w") as f:
        period = 60.0 / tempo
        for k in range(bars * beats_per_bar):
            f.write(f"{k * period:.4f}\t{k % beats_per_bar + 1}\n")
    # The time signature, as the groove file gives it (the beats file says two beats a bar for 6/8).
    with open(os.path.join(out_dir, name + ".meter"), "w") as f:
        f.write(signature + "\n")
    if say_soundfont:
        with open(os.path.join(out_dir, name + ".soundfont"), "w") as f:
            f.write(soundfont + "\n")
    return name


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--songs", type=int, default=120)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--soundfonts", nargs="+", metavar="SF2", help="soundfonts to draw one from per song")
    a = ap.parse_args()
    for sf in a.soundfonts or []:
        if not os.path.isfile(sf):
            ap.error(f"no soundfont {sf}")
    os.makedirs(a.out, exist_ok=True)
    rng = random.Random(a.seed)
    gs = grooves()
    # Half the songs in 4, a quarter in 3 and a quarter in 2 (6/8 felt in 2), whatever the library's
    # shares: every meter needs bars to learn from. Within a meter, its groove files in turn, shuffled.
    by_meter = {n: [g for g in gs if g[1] == n] for n in (2, 3, 4)}  # in 2: the 6/8 march and the files in six
    order = []
    for n, share in ((4, 0.5), (3, 0.25), (2, 0.25)):
        files = by_meter[n]
        order += [files[i % len(files)] for i in range(round(a.songs * share))]
    rng.shuffle(order)
    fonts = a.soundfonts or [SOUNDFONT]
    font_rng = random.Random(f"soundfonts:{a.seed}")  # not rng: the songs stay those of the seed
    jobs = []
    for i, (path, n, sub, names, signature) in enumerate(order):
        base = os.path.splitext(os.path.basename(path))[0]
        picks = rng.sample(names, min(2, len(names)))
        lo, hi = (50, 120) if n == 2 else (72, 180)
        tempo = round(lo * (hi / lo) ** rng.random())
        bars = max(8, round(40.0 / (n * 60.0 / tempo)))  # about 40 s
        jobs.append((a.out, f"mma{i:03d}_{base}", picks, n, sub, tempo, rng.choice(KEYS), rng.choice(PROGRESSIONS), bars,
                     rng.random() < 0.5, a.seed * 100003 + i, signature, font_rng.choice(fonts), bool(a.soundfonts)))
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
        done = list(ex.map(make, jobs))
    print(f"{len(done)} songs in {a.out}")


main()
