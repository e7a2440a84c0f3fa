"""Checks that a clip's beats sit on its audio's onsets: spectral-flux onset strength, lag search, ratios."""
import numpy as np
from scipy.ndimage import maximum_filter1d

N_FFT = 1024
HOP = 110            # 2.5 ms at 44.1 kHz
MAX_LAG_S = 0.100
NEAR_S = 0.030


def music_span(audio, sr, frame_s=0.05, below_loud_db=45.0):
    """First and last audible 50 ms frame: RMS above -45 dB of the loud (95th percentile) frames."""
    n = int(frame_s * sr)
    k = len(audio) // n
    if k == 0:
        return 0.0, len(audio) / sr
    rms = np.sqrt(np.mean(audio[:k * n].reshape(k, n).astype(np.float64) ** 2, axis=1))
    thr = max(np.percentile(rms, 95) * 10 ** (-below_loud_db / 20), 1e-5)
    on = np.nonzero(rms > thr)[0]
    if len(on) == 0:
        return 0.0, 0.0
    return on[0] * frame_s, (on[-1] + 1) * frame_s


def onset_envelope(audio, sr):
    """Half-wave rectified log-magnitude spectral flux, one value per HOP; frame k is centred at
    (k*HOP - N_FFT/2)/sr of the audio (it is zero-padded by N_FFT). Chunked to bound memory on 6-minute clips."""
    x = np.concatenate([np.zeros(N_FFT, np.float32), audio.astype(np.float32), np.zeros(N_FFT, np.float32)])
    win = np.hanning(N_FFT).astype(np.float32)
    n_frames = (len(x) - N_FFT) // HOP + 1
    prev = None
    out = np.zeros(n_frames, np.float32)
    chunk = 4096
    frames = np.lib.stride_tricks.sliding_window_view(x, N_FFT)[::HOP]
    for s in range(0, n_frames, chunk):
        f = frames[s:s + chunk] * win
        mag = np.log1p(1000.0 * np.abs(np.fft.rfft(f, axis=1)))
        d = np.diff(mag, axis=0, prepend=mag[:1] if prev is None else prev[None, :])
        out[s:s + len(f)] = np.maximum(d, 0).sum(axis=1)
        prev = mag[-1]
    return out


def _index(times, sr, n):
    # Frame k is centred at sample k*HOP + N_FFT/2 of the padded signal = k*HOP - N_FFT/2 of the audio.
    idx = np.rint((times * sr + N_FFT / 2) / HOP).astype(int)
    return np.clip(idx, 0, n - 1)


def _lag_scores(envmax, sr, times):
    lags = np.arange(-int(MAX_LAG_S * sr / HOP), int(MAX_LAG_S * sr / HOP) + 1)
    base = _index(times, sr, len(envmax))
    scores = np.array([envmax[np.clip(base + l, 0, len(envmax) - 1)].mean() for l in lags])
    return lags * HOP / sr, scores


def check(env, sr, beats, row_times, music_start, music_end, bias_ms, rng_seed=0):
    envmax = maximum_filter1d(env, 3)
    if len(beats) < 2:
        return dict(lag_ms=0.0, lag_ms_raw=0.0, beat_ratio=0.0, beat_vs_other_rows=0.0, beats_near_onset=0.0,
                    random_near_onset=0.0, segment_lags_ms=[])
    lags, scores = _lag_scores(envmax, sr, beats)
    best = int(np.argmax(scores))
    lag_raw = float(lags[best])
    a, b = _index(np.array([music_start, music_end]), sr, len(env))
    music_mean = float(envmax[a:b].mean()) if b > a else float(envmax.mean())
    beat_strength = float(scores[best])

    rows_in = row_times[(row_times >= music_start) & (row_times <= music_end)]
    is_beat = np.isin(np.rint(rows_in * sr).astype(np.int64), np.rint(beats * sr).astype(np.int64))
    other = envmax[_index(rows_in[~is_beat] + lag_raw, sr, len(env))]
    other_mean = float(other.mean()) if len(other) else float("nan")

    # Fraction of beats with an onset peak within 30 ms, against random times in the music.
    from scipy.signal import find_peaks
    seg = env[a:b]
    thr = float(np.median(seg) + 2.0 * np.median(np.abs(seg - np.median(seg)))) if len(seg) else 0.0
    peaks, _ = find_peaks(env, height=thr, distance=max(1, int(0.02 * sr / HOP)))
    peak_t = (peaks * HOP - N_FFT / 2) / sr

    def near(ts):
        if len(peak_t) == 0 or len(ts) == 0:
            return 0.0
        j = np.clip(np.searchsorted(peak_t, ts), 1, len(peak_t) - 1)
        d = np.minimum(np.abs(peak_t[j] - ts), np.abs(peak_t[j - 1] - ts))
        return float(np.mean(d <= NEAR_S))

    rng = np.random.default_rng(rng_seed)
    rand = rng.uniform(music_start, max(music_end, music_start + 1e-3), size=max(len(beats), 200))
    seg_lags = []
    for part in np.array_split(beats, 4):
        if len(part) >= 8:
            l2, s2 = _lag_scores(envmax, sr, part)
            seg_lags.append(round(float(l2[int(np.argmax(s2))]) * 1000 - bias_ms, 1))
    return dict(
        lag_ms=round(lag_raw * 1000 - bias_ms, 2), lag_ms_raw=round(lag_raw * 1000, 2),
        beat_ratio=round(beat_strength / music_mean, 3) if music_mean > 0 else 0.0,
        beat_vs_other_rows=round(beat_strength / other_mean, 3) if other_mean and other_mean > 0 else 0.0,
        beats_near_onset=round(near(beats + lag_raw), 3), random_near_onset=round(near(np.sort(rand)), 3),
        segment_lags_ms=seg_lags, n_beats=int(len(beats)))


def row_periodicity(env, sr, grid, lag_ms_raw, periods=(2, 3, 4, 6, 8)):
    """Every how many rows the strongest onsets recur: autocorrelation of the onset strength at the row starts
    (in playing order), maximised over the usual row groupings."""
    envmax = maximum_filter1d(env, 3)
    s = envmax[_index(grid.row_times() + lag_ms_raw / 1000.0, sr, len(env))].astype(np.float64)
    s = s - s.mean()
    if len(s) < 64 or not np.any(s):
        return dict(period_rows=None, autocorr={})
    ac = {p: float(np.dot(s[:-p], s[p:]) / np.dot(s, s)) for p in periods}
    return dict(period_rows=max(ac, key=ac.get), autocorr={p: round(v, 3) for p, v in ac.items()})


def detector_bias_ms(sr):
    """Lag this detector reports for clicks placed exactly on the beat times (its own bias)."""
    rng = np.random.default_rng(1)
    n = 20 * sr
    audio = (rng.standard_normal(n) * 1e-4).astype(np.float32)
    beats = np.arange(0.5, 19.5, 0.5)
    click = (rng.standard_normal(int(0.005 * sr)) * np.exp(-np.arange(int(0.005 * sr)) / (0.001 * sr)))
    for t in beats:
        i = int(round(t * sr))
        audio[i:i + len(click)] += 0.8 * click.astype(np.float32)
    env = onset_envelope(audio, sr)
    lags, scores = _lag_scores(maximum_filter1d(env, 3), sr, beats)
    return float(lags[int(np.argmax(scores))]) * 1000
