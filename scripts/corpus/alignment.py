"""Does a rendered clip's audio put its onsets on its beats? Spectral-flux onset strength at the beat times
(shifted by a lag searched over +-100 ms) against its level at any time, and the share of beats with an onset
peak within 30 ms against the share of random times with one.

The detector's own delay is measured on synthetic clicks (detector_bias_s) so that the lag reported is the
audio's: how long after the written beat the instruments speak.
"""
import numpy as np
import scipy.ndimage
import scipy.signal

SR = 44100
HOP = 110  # 2.5 ms
WIN = 1024
MAX_LAG_S = 0.100
HIT_WINDOW_S = 0.030
# A clip aligns when the onset strength at its beats is well above its mean, most beats sit on an onset peak
# and clearly more of them than of random times, and the lag is one a sampled instrument can have.
MIN_RATIO = 1.3
MIN_HIT = 0.60
MIN_HIT_GAIN = 0.20
MAX_ABS_LAG_S = 0.050


def onset_strength(x):
    """Half-wave rectified log-magnitude spectral flux, one value per HOP; frame i is centred on i*HOP."""
    x = np.asarray(x, dtype=np.float32)
    pad = np.concatenate([np.zeros(WIN // 2, np.float32), x, np.zeros(WIN // 2, np.float32)])
    n = 1 + (len(pad) - WIN) // HOP
    window = np.hanning(WIN).astype(np.float32)
    flux = np.zeros(n, np.float32)
    prev = None
    for lo in range(0, n, 4096):  # in blocks: a whole song's spectrogram is hundreds of MB
        hi = min(n, lo + 4096)
        idx = np.arange(lo, hi)[:, None] * HOP + np.arange(WIN)[None, :]
        mag = np.log1p(100.0 * np.abs(np.fft.rfft(pad[idx] * window, axis=1))).astype(np.float32)
        if prev is None:
            d = np.diff(mag, axis=0, prepend=mag[:1])
        else:
            d = np.diff(mag, axis=0, prepend=prev[None, :])
        flux[lo:hi] = np.maximum(d, 0).sum(axis=1)
        prev = mag[-1]
    return flux


def _peaks(env):
    """Local maxima (over +-25 ms) that stand out of the local level (median over 1 s plus a margin)."""
    r = int(0.025 * SR / HOP)
    local_max = scipy.ndimage.maximum_filter1d(env, 2 * r + 1)
    base = scipy.ndimage.median_filter(env, size=int(1.0 * SR / HOP) | 1, mode="nearest")
    spread = np.median(np.abs(env - np.median(env))) + 1e-9
    return np.flatnonzero((env == local_max) & (env > base + 2.0 * spread))


def _hits(times, peak_times):
    if len(peak_times) == 0 or len(times) == 0:
        return 0.0
    j = np.clip(np.searchsorted(peak_times, times), 1, len(peak_times) - 1)
    d = np.minimum(np.abs(peak_times[j] - times), np.abs(peak_times[j - 1] - times))
    return float(np.mean(d <= HIT_WINDOW_S))


def check(x, beat_times, seed=0, bias_s=0.0):
    """Alignment of audio x (mono, SR) with beat_times (s). Returns a dict: lag_s (detector bias removed),
    strength_ratio (mean onset strength at beats+lag / mean over the music), hit_beats, hit_random."""
    env = onset_strength(x)
    beats = np.asarray(beat_times, float)
    frames_t = np.arange(len(env)) * HOP / SR
    # A peak is +-1 frame wide at best: score each frame by the maximum over +-5 ms around it.
    smooth = scipy.ndimage.maximum_filter1d(env, 5)
    lo, hi = beats[0], beats[-1]
    span = (frames_t >= lo) & (frames_t <= hi)
    baseline = float(np.mean(smooth[span])) + 1e-9
    lags = np.arange(-MAX_LAG_S, MAX_LAG_S + 1e-9, HOP / SR)
    scores = []
    for lag in lags:
        f = np.clip(np.round((beats + lag) * SR / HOP).astype(int), 0, len(env) - 1)
        scores.append(float(np.mean(smooth[f])))
    best = int(np.argmax(scores))
    lag = float(lags[best])
    peak_t = np.sort(frames_t[_peaks(env)])
    rng = np.random.default_rng(seed)
    random_t = rng.uniform(lo, hi, size=max(200, len(beats)))
    return {
        "lag_s": lag - bias_s,
        "strength_ratio": scores[best] / baseline,
        "hit_beats": _hits(beats + lag, peak_t),
        "hit_random": _hits(random_t + lag, peak_t),
    }


def passes(al):
    return (al["strength_ratio"] >= MIN_RATIO and al["hit_beats"] >= MIN_HIT
            and al["hit_beats"] - al["hit_random"] >= MIN_HIT_GAIN and abs(al["lag_s"]) <= MAX_ABS_LAG_S)


def describe(al):
    return (f"lag {1000 * al['lag_s']:+.1f} ms, ratio {al['strength_ratio']:.2f}, hits {al['hit_beats']:.2f} "
            f"vs random {al['hit_random']:.2f}")


def detector_bias_s():
    """Where the detector puts the onset of a sharp click: its lag on a click track."""
    rng = np.random.default_rng(1)
    x = np.zeros(SR * 20, np.float32)
    times = np.arange(1.0, 19.0, 0.5) + rng.uniform(0, 0.01, 36)
    burst = (rng.standard_normal(int(0.01 * SR)) * np.exp(-np.arange(int(0.01 * SR)) / (0.002 * SR))).astype(np.float32)
    for t in times:
        i = int(round(t * SR))
        x[i:i + len(burst)] += 0.5 * burst
    return check(x, times)["lag_s"]
