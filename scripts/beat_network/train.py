#!/usr/bin/python3
"""Trains d2m's beat networks (rt/beat/beat_network.hpp): a non-causal one for offline tracking and a
causal one for live, from annotated audio (CLIP.flac or CLIP.wav with CLIP.beats beside it:
`time<TAB>position in bar`, 1 = downbeat), and writes them in the text form d2m reads.

The spectrogram is d2m's own (`d2m beat-network features`), so the network learns from exactly what it
will hear; the forward pass here is the one rt/beat/beat_network.cpp computes (checked by --check).
Real recordings differ from renders in level, EQ, bandwidth, noise, room and dynamics, so every crop is
changed in those ways on the fly, in the linear magnitude domain of the bands, and stretched in time.

Validation clips (--validate DIR...) choose the checkpoint and are never trained on.

Usage:
  train.py --d2m build/release/d2m --train DIR... [--validate DIR...] --out OUT_DIR [--minutes M]
  train.py --d2m build/release/d2m --check WORK_DIR   (CI: a few clips, a few steps; the loss falls and
                                                       d2m's forward pass equals torch's within 1e-4)
"""
import argparse
import concurrent.futures
import glob
import hashlib
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

FRAME_RATE = 44100.0 / 512


# ---------------------------------------------------------------- data

def read_beats(path):
    times, pos = [], []
    for line in open(path):
        parts = line.split()
        if not parts:
            continue
        times.append(float(parts[0]))
        pos.append(int(float(parts[1])) if len(parts) > 1 else 0)
    return np.array(times), np.array(pos)


def audio_files(dirs):
    out = []
    for d in dirs:
        for ext in ("flac", "wav"):
            for f in sorted(glob.glob(os.path.join(d, "**", "*." + ext), recursive=True)):
                if os.path.exists(os.path.splitext(f)[0] + ".beats"):
                    out.append(f)
    return out


def features(d2m, audio, cache):
    """d2m's spectrogram of `audio` (frames x bands, float16) and its frame-0 time, cached by content."""
    st = os.stat(audio)
    key = hashlib.sha1(f"{os.path.abspath(audio)}:{st.st_size}:{st.st_mtime_ns}".encode()).hexdigest()[:16]
    npy = os.path.join(cache, key + ".npy")
    meta = os.path.join(cache, key + ".json")
    if not (os.path.exists(npy) and os.path.exists(meta)):
        r = subprocess.run([d2m, "beat-network", "features", audio, "-o", npy], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"{audio}: {r.stderr.strip()}")
        with open(meta, "w") as f:
            f.write(r.stdout)
    m = json.load(open(meta))
    return np.load(npy).astype(np.float16), m["time_offset"]


class Clip:
    def __init__(self, audio, spec, offset):
        self.name = os.path.splitext(os.path.basename(audio))[0]
        self.audio = audio
        self.spec = spec
        self.offset = offset
        self.beats, self.pos = read_beats(os.path.splitext(audio)[0] + ".beats")
        # Downbeats are learnt only from clips that mark them.
        self.has_downbeats = bool(np.any(self.pos == 1)) and bool(np.any(self.pos > 1))


def load_clips(d2m, files, cache, jobs=2):
    os.makedirs(cache, exist_ok=True)
    clips = []
    with concurrent.futures.ThreadPoolExecutor(jobs) as ex:
        futs = {ex.submit(features, d2m, f, cache): f for f in files}
        for fut in concurrent.futures.as_completed(futs):
            f = futs[fut]
            try:
                spec, off = fut.result()
            except RuntimeError as e:
                print(f"train: skipped {e}", file=sys.stderr)
                continue
            c = Clip(f, spec, off)
            if len(c.beats) >= 4 and len(spec) > 200:
                clips.append(c)
    clips.sort(key=lambda c: c.audio)
    return clips


# ---------------------------------------------------------------- augmentation

def augment(bands, rng):
    """Level, EQ, bandwidth, noise, room and dynamics, applied to log(1 + |X|) bands through |X|."""
    mag = np.expm1(bands.astype(np.float32))
    T, B = mag.shape
    idx = np.arange(B) / max(1, B - 1)
    db = rng.uniform(-30, 10) + rng.uniform(-12, 12) * (idx - 0.5)
    for _ in range(rng.integers(0, 3)):
        db = db + rng.uniform(-9, 9) * np.exp(-0.5 * ((idx - rng.uniform(0, 1)) / rng.uniform(0.04, 0.2)) ** 2)
    if rng.random() < 0.4:  # band-limited: a phone, an old recording, an 8 kHz copy
        cut = rng.uniform(0.55, 0.97)
        db = db - np.clip((idx - cut) * 600, 0, 80)
    if rng.random() < 0.2:  # no bass: small speakers, a phone
        cut = rng.uniform(0.05, 0.25)
        db = db - np.clip((cut - idx) * 300, 0, 40)
    mag = mag * (10 ** (db / 20))[None, :].astype(np.float32)
    if rng.random() < 0.3:  # a room: each band rings on
        decay = math.exp(-1 / (rng.uniform(0.05, 0.6) * FRAME_RATE))
        wet = rng.uniform(0.2, 0.8)
        tail = np.zeros(B, np.float32)
        out = np.empty_like(mag)
        for t in range(T):
            tail = np.maximum(tail * decay, mag[t])
            out[t] = mag[t] + wet * tail
        mag = out
    if rng.random() < 0.3:  # dynamic-range compression: loud frames turned down
        e = mag.mean(axis=1) + 1e-6
        ref = np.convolve(e, np.ones(9) / 9, mode="same")
        mag = mag * ((e / ref.mean()) ** -rng.uniform(0.1, 0.5))[:, None]
    if rng.random() < 0.3:  # noise: hiss or crowd under the music
        level = np.median(mag) * 10 ** (rng.uniform(-30, 0) / 20)
        mag = mag + level * rng.rayleigh(1.0, size=mag.shape).astype(np.float32)
    return np.log1p(np.maximum(mag, 0)).astype(np.float32)


def stretch(spec, start, frames, s):
    """`frames` frames from `start` at s source frames per frame (linear interpolation)."""
    src = start + np.arange(frames + 1) * s  # one more: the rise of the first frame needs the one before
    src = src - s
    i0 = np.clip(np.floor(src).astype(int), 0, len(spec) - 1)
    i1 = np.clip(i0 + 1, 0, len(spec) - 1)
    w = (src - np.floor(src))[:, None].astype(np.float32)
    return spec[i0].astype(np.float32) * (1 - w) + spec[i1].astype(np.float32) * w


def targets(clip, start, frames, s):
    """Per frame (no beat, beat, downbeat, some beat): 1 at the frame nearest each beat, half beside it."""
    y = np.zeros((4, frames), np.float32)
    y[0] = 1
    pos = (clip.beats - clip.offset) * FRAME_RATE  # source frame of each beat
    j = np.rint((pos - start) / s).astype(int)
    for jj, p in zip(j, clip.pos):
        if not (0 <= jj < frames):
            continue
        c = 3 if not clip.has_downbeats else (2 if p == 1 else 1)
        for k, w in ((jj, 1.0), (jj - 1, 0.5), (jj + 1, 0.5)):
            if 0 <= k < frames and y[0, k] > 0 and (w == 1.0 or y[0, k] == 1):
                y[:, k] = 0
                y[0, k] = 1 - w
                y[c, k] = w
    return y


def network_input(bands):
    """[bands, rise over the frame before] as rt/beat/beat_network.cpp forms it; bands has one extra first frame."""
    rise = np.maximum(0, bands[1:] - bands[:-1])
    return np.concatenate([bands[1:], rise], axis=1)


def batch(clips, weights, frames, rng, aug=True):
    xs, ys = [], []
    for _ in range(BATCH):
        c = clips[rng.choice(len(clips), p=weights)]
        s = math.exp(rng.uniform(math.log(0.8), math.log(1.25))) if aug else 1.0
        need = int(frames * s) + 3
        start = rng.integers(0, max(1, len(c.spec) - need)) + 1
        b = stretch(c.spec, start, frames, s)
        if aug:
            b = augment(b, rng)
        xs.append(network_input(b).T)
        ys.append(targets(c, start, frames, s))
    return torch.from_numpy(np.stack(xs)), torch.from_numpy(np.stack(ys))


BATCH = 8


# ---------------------------------------------------------------- the network

class BeatNet(nn.Module):
    def __init__(self, bands, channels=32, blocks=9, causal=True, dropout=0.1):
        super().__init__()
        self.bands, self.channels, self.causal = bands, channels, causal
        self.register_buffer("mean", torch.zeros(2 * bands))
        self.register_buffer("std", torch.ones(2 * bands))
        self.inp = nn.Conv1d(2 * bands, channels, 3)
        self.dil = nn.ModuleList([nn.Conv1d(channels, channels, 3, dilation=2 ** l) for l in range(blocks)])
        self.mix = nn.ModuleList([nn.Conv1d(channels, channels, 1) for _ in range(blocks)])
        self.out = nn.Conv1d(channels, 3, 1)
        self.drop = nn.Dropout(dropout)

    def pad(self, x, d):
        return F.pad(x, (2 * d, 0) if self.causal else (d, d))

    def forward(self, x):
        # The normalisation after the padding: the same as d2m's first layer with it folded in, whose
        # padding is zeros of the raw input.
        x = (self.pad(x, 1) - self.mean[None, :, None]) / self.std[None, :, None]
        h = F.elu(self.inp(x))
        for l, (dc, mc) in enumerate(zip(self.dil, self.mix)):
            h = h + mc(self.drop(F.elu(dc(self.pad(h, 2 ** l)))))
        return self.out(h)

    def export(self, path):
        def conv(name, c, w=None, b=None):
            w = (c.weight if w is None else w).detach().double().numpy()  # [out, in, taps]
            b = (c.bias if b is None else b).detach().double().numpy()
            lines = [f"conv {name} {w.shape[1]} {w.shape[0]} {w.shape[2]} {c.dilation[0]}"]
            for k in range(w.shape[2]):
                for o in range(w.shape[0]):
                    lines.append(" ".join(f"{v:.9g}" for v in w[o, :, k]))
            lines.append(" ".join(f"{v:.9g}" for v in b))
            return lines
        # Fold the normalisation into the first layer: W' = W / std, b' = b - sum W mean / std.
        w = self.inp.weight / self.std[None, :, None]
        b = self.inp.bias - (w * self.mean[None, :, None]).sum(dim=(1, 2))
        lines = ["d2m-beat-network 1", f"causal {int(self.causal)}", f"bands {self.bands}", f"channels {self.channels}",
                 f"blocks {len(self.dil)}", "offset_ms 0"]
        lines += conv("input", self.inp, w, b)
        for dc, mc in zip(self.dil, self.mix):
            lines += conv("dilated", dc) + conv("mixing", mc)
        lines += conv("output", self.out)
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            f.write("\n".join(lines) + "\n")
        os.replace(tmp, path)


def loss_of(logits, y):
    lp = F.log_softmax(logits, dim=1)
    any_beat = torch.logsumexp(lp[:, 1:3], dim=1, keepdim=True)
    lp4 = torch.cat([lp, any_beat], dim=1)
    return -(y * lp4).sum(dim=1).mean()


# ---------------------------------------------------------------- validation

def peak_beats(act, offset, threshold=0.3):
    """Beats by peak picking (a quick validation figure; d2m decodes with its bar-pointer model)."""
    p = act[:, 1] + act[:, 2]
    pk = (p[1:-1] >= p[:-2]) & (p[1:-1] > p[2:]) & (p[1:-1] > threshold)
    idx = np.nonzero(pk)[0] + 1
    keep = []
    for i in idx:  # at most one beat per 0.2 s
        if not keep or i - keep[-1] > 0.2 * FRAME_RATE:
            keep.append(i)
        elif p[i] > p[keep[-1]]:
            keep[-1] = i
    return offset + np.array(keep) / FRAME_RATE


def full_input(spec):
    b = np.concatenate([np.zeros((1, spec.shape[1]), np.float32), spec.astype(np.float32)])
    return torch.from_numpy(network_input(b).T[None])


def bar_phase_f(act, clip):
    """Downbeat F of the bar phase the downbeat probability picks on the clip's own beats and meter (one
    phase per clip: the largest mean over the beats, within 3 frames of each) -- what the downbeat output
    is worth to offline/music/downbeat_phase, apart from the beats. None for a clip without bars."""
    import mir_eval
    if not clip.has_downbeats:
        return None
    meter = int(clip.pos.max())
    frames = np.rint((clip.beats - clip.offset) * FRAME_RATE).astype(int)
    at = np.array([act[max(0, k - 3):k + 4, 2].max() if 0 <= k < len(act) else 0.0 for k in frames])
    phase = int(np.argmax([at[p::meter].mean() for p in range(meter)]))
    return mir_eval.beat.f_measure(mir_eval.beat.trim_beats(clip.beats[clip.pos == 1]),
                                   mir_eval.beat.trim_beats(clip.beats[phase::meter]))


def validate(net, clips):
    """Peak-picked beat F, loss, and the bar phase's downbeat F (bar_phase_f), means over the clips."""
    import mir_eval
    net.eval()
    fs, losses, dfs = [], [], []
    with torch.no_grad():
        for c in clips:
            logits = net(full_input(c.spec))
            y = torch.from_numpy(targets(c, 0, len(c.spec), 1.0)[None])
            losses.append(float(loss_of(logits, y)))
            act = F.softmax(logits, dim=1)[0].numpy().T
            est = mir_eval.beat.trim_beats(peak_beats(act, c.offset))
            ref = mir_eval.beat.trim_beats(c.beats)
            fs.append(mir_eval.beat.f_measure(ref, est))
            d = bar_phase_f(act, c)
            if d is not None:
                dfs.append(d)
    net.train()
    return float(np.mean(fs)), float(np.mean(losses)), float(np.mean(dfs)) if dfs else None


# ---------------------------------------------------------------- training

def train(args):
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    t0 = time.time()
    files, names = [], set()
    for f in audio_files(args.train):
        if os.path.basename(f) not in names and "/_work/" not in f:
            names.add(os.path.basename(f))
            files.append(f)
    train_clips = load_clips(args.d2m, files, args.cache)
    val_clips = load_clips(args.d2m, audio_files(args.validate), args.cache) if args.validate else []
    hours = sum(len(c.spec) for c in train_clips) / FRAME_RATE / 3600
    print(f"train: {len(train_clips)} clips ({hours:.2f} h), {len(val_clips)} validation clips; features in {time.time() - t0:.0f} s", flush=True)
    bands = train_clips[0].spec.shape[1]
    # The input's normalisation, from the training clips.
    sample = np.concatenate([network_input(np.concatenate([np.zeros((1, bands), np.float32), c.spec[:4000].astype(np.float32)]))
                             for c in train_clips[:: max(1, len(train_clips) // 200)]])
    mean, std = sample.mean(axis=0), sample.std(axis=0) + 1e-3
    lengths = np.array([len(c.spec) for c in train_clips], float)
    weights = lengths / lengths.sum()
    nets = {}
    for kind, causal in (("offline", False), ("live", True)):
        if args.only and kind != args.only:
            continue
        n = BeatNet(bands, args.channels, args.blocks, causal)
        n.mean.copy_(torch.from_numpy(mean))
        n.std.copy_(torch.from_numpy(std))
        nets[kind] = n
    opts = {k: torch.optim.AdamW(n.parameters(), lr=args.lr, weight_decay=1e-4) for k, n in nets.items()}
    best = {k: (-1.0, None) for k in nets}
    log = []
    budget = args.minutes * 60
    start = time.time()
    step, total = 0, args.steps or 10 ** 9
    first_losses = {k: [] for k in nets}
    last_losses = {k: [] for k in nets}
    # Known by name: a corpus built in X.partial and renamed to X when whole is not taken twice.
    known = {os.path.basename(c.audio) for c in train_clips}
    while step < total:
        if args.rescan_every and step and step % args.rescan_every == 0:
            # A corpus still being built: its newer clips join as they are finished.
            fresh = []
            for f in audio_files(args.train):
                if "/_work/" in f:
                    continue
                try:
                    if (os.path.basename(f) not in known and time.time() - os.stat(f).st_mtime > 60
                            and time.time() - os.stat(os.path.splitext(f)[0] + ".beats").st_mtime > 60):
                        fresh.append(f)
                        known.add(os.path.basename(f))
                except FileNotFoundError:  # renamed away as it was looked at
                    pass
            if fresh:
                train_clips += load_clips(args.d2m, fresh, args.cache)
                lengths = np.array([len(c.spec) for c in train_clips], float)
                weights = lengths / lengths.sum()
                hours = lengths.sum() / FRAME_RATE / 3600
                print(f"train: {len(train_clips)} clips ({hours:.2f} h) at step {step}", flush=True)
        x, y = batch(train_clips, weights, args.frames, rng, aug=not args.no_augment)
        frac = min(1.0, (time.time() - start) / budget) if not args.steps else step / total
        lr = args.lr * (0.05 + 0.95 * 0.5 * (1 + math.cos(math.pi * frac)))
        for k, n in nets.items():
            for g in opts[k].param_groups:
                g["lr"] = lr
            loss = loss_of(n(x), y)
            opts[k].zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(n.parameters(), 5.0)
            opts[k].step()
            (first_losses if step < 20 else last_losses)[k].append(float(loss))
            last_losses[k] = last_losses[k][-20:]
        step += 1
        done = not args.steps and time.time() - start > budget
        if step % args.eval_every == 0 or done or step == total:
            row = {"step": step, "minutes": round((time.time() - start) / 60, 1), "lr": lr}
            for k, n in nets.items():
                row[k + "_train_loss"] = float(np.mean(last_losses[k])) if last_losses[k] else None
                if val_clips:
                    f, vl, df = validate(n, val_clips)
                    row[k + "_val_f"], row[k + "_val_loss"], row[k + "_val_downbeat_f"] = f, vl, df
                    # The checkpoint: beats and bars alike (the mean of the two F), where the
                    # validation clips have bars.
                    score = f if df is None else 0.5 * (f + df)
                    if score > best[k][0]:
                        best[k] = (score, {kk: v.clone() for kk, v in n.state_dict().items()})
                        n.export(os.path.join(args.out, k + ".txt"))
                else:
                    n.export(os.path.join(args.out, k + ".txt"))
            log.append(row)
            print("train: " + json.dumps(row), flush=True)
            with open(os.path.join(args.out, "training_log.json"), "w") as f:
                json.dump({"clips": len(train_clips), "hours": hours, "log": log, "args": vars(args),
                           "trained_on": sorted(os.path.abspath(c.audio) for c in train_clips),
                           "best": {k: v[0] for k, v in best.items()}}, f, indent=1)
        if done:
            break
    return nets, first_losses, last_losses, train_clips


def calibrate(d2m, path, work):
    """Measures where the network's beats fall on click tracks (90-150 bpm) and stores the median lag as
    the network's offset, so that its beats land on the onsets it hears."""
    import scipy.io.wavfile
    sr, lags = 44100, []
    causal = " causal 1" in " " + " ".join(open(path).read().split()[:4])
    text = open(path).read().replace("offset_ms ", "offset_ms_was ", 1)
    lines = text.split("\n")
    lines = [l for l in lines if not l.startswith("offset_ms_was ")]
    zero = os.path.join(work, "uncalibrated.txt")
    with open(zero, "w") as f:
        f.write("\n".join(lines[:5] + ["offset_ms 0"] + lines[5:]))
    for bpm in (90, 110, 130, 150):
        x = np.zeros(sr * 30, np.float32)
        n = np.arange(441)
        times = np.arange(0.5, 29.5, 60 / bpm)
        for t in times:
            i = int(round(t * sr))
            x[i:i + 441] += 0.8 * np.sin(2 * np.pi * 1000 * n / sr) * np.exp(-n / 60)
        wav = os.path.join(work, f"clicks{bpm}.wav")
        scipy.io.wavfile.write(wav, sr, x)
        out = subprocess.run([d2m, "beats", wav, "--network", zero] + (["--online"] if causal else []),
                             capture_output=True, text=True, check=True).stdout.split()
        est = np.array([float(v) for v in out])
        for e in est[est > 5]:
            lags.append(e - times[np.argmin(np.abs(times - e))])
    offset = int(round(-1000 * float(np.median(lags)))) if lags else 0
    offset = max(-200, min(200, offset))
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(lines[:5] + [f"offset_ms {offset}"] + lines[5:]))
    os.replace(path + ".tmp", path)
    return offset


def check(args):
    """CI: train briefly on a few clips; the loss must fall, and d2m's forward pass (batch and, for the
    causal network, frame by frame) must equal torch's within 1e-4 on a stored input."""
    os.makedirs(args.check, exist_ok=True)
    args.out, args.cache = args.check, os.path.join(args.check, "cache")
    args.minutes, args.steps, args.eval_every = 10, 60, 60
    args.channels, args.blocks, args.frames, args.validate = 8, 4, 256, []
    global BATCH
    BATCH = 4
    nets, first, last, clips = train(args)
    ok = True
    for k, n in nets.items():
        a, b = float(np.mean(first[k])), float(np.mean(last[k]))
        print(f"check: {k} loss {a:.4f} -> {b:.4f}")
        if not b < a:
            print(f"check: FAILED: the {k} network's loss did not fall", file=sys.stderr)
            ok = False
        n.eval()
        spec = clips[0].spec[:700].astype(np.float32)
        inp = os.path.join(args.check, "input.npy")
        np.save(inp, spec)
        with torch.no_grad():
            want = F.softmax(n(full_input(spec)), dim=1)[0].numpy().T
        net_path = os.path.join(args.check, k + ".txt")
        n.export(net_path)
        modes = [[], ["--stream"]] if n.causal else [[]]
        for mode in modes:
            out = os.path.join(args.check, f"{k}{''.join(mode)}.npy")
            subprocess.run([args.d2m, "beat-network", "activations", "--spectrogram", inp, "--network", net_path, "-o", out] + mode, check=True)
            got = np.load(out)
            err = float(np.abs(got - want).max())
            print(f"check: {k} {' '.join(mode) or 'batch'}: d2m and torch differ by at most {err:.2e}")
            if not (got.shape == want.shape and err <= 1e-4):
                print(f"check: FAILED: d2m's {k} forward pass differs from torch's", file=sys.stderr)
                ok = False
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--d2m", required=True)
    ap.add_argument("--train", nargs="*", default=[])
    ap.add_argument("--validate", nargs="*", default=[])
    ap.add_argument("--out")
    ap.add_argument("--cache", default=os.path.expanduser("~/.cache/d2m-beat-network"))
    ap.add_argument("--minutes", type=float, default=40)
    ap.add_argument("--steps", type=int, default=0)
    ap.add_argument("--eval-every", type=int, default=300)
    ap.add_argument("--channels", type=int, default=32)
    ap.add_argument("--blocks", type=int, default=9)
    ap.add_argument("--frames", type=int, default=1536)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", choices=["offline", "live"])
    ap.add_argument("--no-augment", action="store_true")
    ap.add_argument("--rescan-every", type=int, default=0, help="steps between looks for new clips in the --train folders")
    ap.add_argument("--check")
    ap.add_argument("--calibrate", nargs="*", help="networks whose offset to measure on click tracks and store")
    args = ap.parse_args()
    if args.calibrate:
        import tempfile
        for p in args.calibrate:
            with tempfile.TemporaryDirectory() as work:
                print(f"calibrate: {p}: offset {calibrate(args.d2m, p, work)} ms")
        return
    if args.check:
        args.train = args.train or []
        sys.exit(check(args))
    if not args.train or not args.out:
        ap.error("--train and --out are needed (or --check)")
    os.makedirs(args.out, exist_ok=True)
    train(args)


if __name__ == "__main__":
    main()
