"""Which rows of a tracker module are beats and which beats are downbeats.

The phase is exact (a beat starts on a row), but how many rows make a beat is stored only in Impulse Tracker's
row highlight. The rule: start from the highlight where the file has one, else from 4 rows a beat (16th-note
rows, the trackers' convention); then double the rows per beat while the beat would be faster than FAST_BPM and
halve it while it would be slower than SLOW_BPM; sections whose speed change doubles or halves the row rate
get their own rows per beat by the same rule. Bars: the IT measure highlight where it divides into beats;
otherwise 4 beats, unless the pattern length (pattern starts are bar starts) has a whole number of 3-beat bars
and not of 4-beat ones.
"""
import numpy as np

FAST_BPM = 200.0
SLOW_BPM = 60.0
DEFAULT_RPB = 4


# A section whose beat would leave [SLOW_BPM, FAST_BPM] by more than this factor at the file's rows per beat
# (a speed change that doubles or halves the row rate) gets its own rows per beat; smaller tempo changes keep
# the file's, so the beat level does not flip back and forth around a threshold.
SECTION_SLACK = 1.25
# Rows longer than this are pauses (e.g. speed 255 held at a song's end), not part of any beat.
PAUSE_ROW_S = 1.0


class Grid:
    """The logged row starts of one render: sample, order, pattern, row, speed, tempo per row."""

    def __init__(self, rows, pattern_rows, sr, n_samples):
        self.rows = rows
        self.sr = sr
        self.pattern_rows = pattern_rows
        starts = rows[:, 0]
        dur = np.diff(np.append(starts, n_samples)).astype(float)
        if len(dur) > 1:
            dur[-1] = min(dur[-1], dur[-2])  # the last row's end is the song's tail, not a row length
        self.row_dur = dur / sr
        # The row length that covers the most time (time-weighted median) sets the file's tempo.
        d = self.row_dur[self.row_dur < PAUSE_ROW_S]
        if len(d) == 0:
            d = self.row_dur
        order = np.argsort(d)
        cum = np.cumsum(d[order])
        self.typical_row_s = float(d[order][np.searchsorted(cum, cum[-1] / 2)])
        # Sections: one per visit of an order (a pattern played once), with its median row length.
        change = np.ones(len(rows), bool)
        change[1:] = (rows[1:, 1] != rows[:-1, 1]) | (rows[1:, 2] != rows[:-1, 2])
        self.section = np.cumsum(change) - 1
        self.section_row_s = np.array([np.median(self.row_dur[self.section == k])
                                       for k in range(self.section[-1] + 1)])
        # Dominant pattern length, weighted by the rows played in each pattern.
        counts = {}
        for p in rows[:, 2]:
            n = pattern_rows.get(int(p))
            if n:
                counts[n] = counts.get(n, 0) + 1
        self.pattern_len = max(counts, key=counts.get) if counts else 64

    def row_times(self):
        return self.rows[:, 0] / self.sr

    def bpm(self, rpb, row_s=None):
        return 60.0 / (rpb * (self.typical_row_s if row_s is None else row_s))

    def section_rpb(self, file_rpb):
        """Rows per beat of every section (0 = no beat: a pause). See SECTION_SLACK."""
        out = np.zeros(len(self.section_row_s), int)
        for k, row_s in enumerate(self.section_row_s):
            bpm = self.bpm(file_rpb, row_s)
            if SLOW_BPM / SECTION_SLACK <= bpm <= FAST_BPM * SECTION_SLACK:
                out[k] = file_rpb
                continue
            rpb = fit_octave(self, file_rpb, row_s)[0]
            bpm = self.bpm(rpb, row_s)
            out[k] = rpb if SLOW_BPM / SECTION_SLACK <= bpm <= FAST_BPM * SECTION_SLACK else 0
        return out

    def beats(self, file_rpb, beats_per_bar):
        rpb = self.section_rpb(file_rpb)[self.section]
        rpb[self.row_dur >= PAUSE_ROW_S] = 0
        r = self.rows[:, 3]
        is_beat = (rpb > 0) & (r % np.maximum(rpb, 1) == 0)
        times = self.rows[is_beat, 0] / self.sr
        rpb_b = rpb[is_beat]
        pos = (r[is_beat] % (rpb_b * beats_per_bar)) // rpb_b + 1
        return times, pos.astype(int)

    def section_summary(self, file_rpb):
        """Seconds of music at each rows-per-beat (0 = pauses without beats)."""
        rpb = self.section_rpb(file_rpb)[self.section]
        rpb[self.row_dur >= PAUSE_ROW_S] = 0
        return {int(k): round(float(self.row_dur[rpb == k].sum()), 2) for k in np.unique(rpb)}

    def beat_tempo_range(self, rpb, beat_times):
        ibi = np.diff(beat_times)
        ibi = ibi[ibi > 0]
        if len(ibi) == 0:
            return dict(median=0.0, min=0.0, max=0.0, p5=0.0, p95=0.0)
        bpm = 60.0 / ibi
        # The extremes include beats cut short by pattern breaks; p5/p95 are the typical range.
        return dict(median=round(float(np.median(bpm)), 2), min=round(float(bpm.min()), 2),
                    max=round(float(bpm.max()), 2), p5=round(float(np.percentile(bpm, 5)), 2),
                    p95=round(float(np.percentile(bpm, 95)), 2), at_typical_row=round(self.bpm(rpb), 2))


def fit_octave(grid, rpb, row_s=None):
    """Doubles/halves rows per beat into [SLOW_BPM, FAST_BPM]; returns (rpb, note)."""
    start = rpb
    while grid.bpm(rpb, row_s) > FAST_BPM:
        rpb *= 2
    while grid.bpm(rpb, row_s) < SLOW_BPM and rpb % 2 == 0:
        rpb //= 2
    if rpb == start:
        return rpb, ""
    return rpb, (f"; {'doubled' if rpb > start else 'halved'} to {rpb} "
                 f"({grid.bpm(start, row_s):.0f} bpm at {start} rows)")


def choose(grid, it_rpb, it_rpm):
    if it_rpb:
        rpb, note = fit_octave(grid, it_rpb)
        rpb_how = f"IT highlight {it_rpb} rows a beat{note}"
    else:
        rpb, note = fit_octave(grid, DEFAULT_RPB)
        rpb_how = f"rule: {DEFAULT_RPB} rows a beat{note}"
    bpb = None
    if it_rpm and it_rpm % rpb == 0 and 2 <= it_rpm // rpb <= 12:
        bpb = it_rpm // rpb
        bpb_how = f"IT measure highlight {it_rpm} rows"
        if bpb == 2:  # a 2-beat measure after doubling the beat: read it as half of a 4-beat bar
            bpb, bpb_how = 4, bpb_how + " = 2 beats, taken as half a 4-beat bar"
    if bpb is None:
        n = grid.pattern_len / rpb
        if n == int(n) and int(n) % 4 != 0 and int(n) % 3 == 0:
            bpb, bpb_how = 3, f"pattern length {grid.pattern_len} rows = {int(n)} beats: 3-beat bars"
        else:
            bpb, bpb_how = 4, f"default 4 (pattern length {grid.pattern_len} rows = {n:g} beats)"
    sections = grid.section_summary(rpb)
    if len(sections) > 1 or rpb not in sections:
        rpb_how += "; by section (speed changes): " + ", ".join(
            f"{k or 'no beat'}: {v:.0f} s" for k, v in sections.items())
    return dict(rows_per_beat=rpb, beats_per_bar=bpb, rows_per_bar=rpb * bpb, rpb_how=rpb_how, bpb_how=bpb_how,
                bpm=round(grid.bpm(rpb), 2), seconds_by_rows_per_beat=sections, octave_fitted=bool(note),
                by_section=len(sections) > 1 or rpb not in sections, source="IT highlight" if it_rpb else "rule")


def _ratio_label(a, b):
    if a == b:
        return "same"
    r = a / b
    for v, name in ((2, "x2"), (0.5, "x1/2"), (4, "x4"), (0.25, "x1/4"), (1.5, "x3/2"), (2 / 3, "x2/3"), (3, "x3"),
                    (1 / 3, "x1/3")):
        if abs(r - v) < 1e-9:
            return name
    return f"x{r:.3g}"


def _count(values):
    d = {}
    for v in values:
        d[v] = d.get(v, 0) + 1
    return dict(sorted(d.items(), key=lambda kv: -kv[1]))


def summarise(kept, dropped, results):
    """The rule's validation figures over every file that rendered (kept or dropped)."""
    rendered = [r for r in results if "choice" in r]
    hl = [r for r in rendered if r.get("it_rpb")]
    out = {}
    if hl:
        raw_in_range = sum(SLOW_BPM <= r["choice"]["bpm"] * r["choice"]["rows_per_beat"] / r["it_rpb"] <= FAST_BPM
                           for r in hl)
        out["it_highlight_validation"] = dict(
            files_with_highlight=len(hl),
            it_files=sum(1 for r in rendered if r["facts"].get("type") in ("it", "mptm")),
            highlight_values=_count(f"{r['it_rpb']}/{r['it_rpm']}" for r in hl),
            raw_highlight_beat_in_60_200_bpm=raw_in_range,
            blind_rule_vs_raw_highlight=_count(_ratio_label(r["blind"]["rows_per_beat"], r["it_rpb"]) for r in hl),
            blind_rule_vs_used_rpb=_count(_ratio_label(r["blind"]["rows_per_beat"], r["choice"]["rows_per_beat"])
                                          for r in hl),
            blind_rows_per_bar_vs_measure_highlight=_count(
                _ratio_label(r["blind"]["rows_per_bar"], r["it_rpm"]) for r in hl if r["it_rpm"]),
            blind_beats_per_bar_vs_used=_count(
                f"{r['blind']['beats_per_bar']} vs {r['choice']['beats_per_bar']}" for r in hl),
            files=[dict(file=r["item"]["name"], highlight=f"{r['it_rpb']}/{r['it_rpm']}",
                        used=f"{r['choice']['rows_per_beat']}/{r['choice']['rows_per_bar']}",
                        blind=f"{r['blind']['rows_per_beat']}/{r['blind']['rows_per_bar']}",
                        bpm_used=r["choice"]["bpm"], onset_period=r["period"]["period_rows"]) for r in hl])
    per = [r for r in rendered if r.get("period") and r["period"]["period_rows"]]
    out["strongest_onset_period"] = dict(
        period_rows=_count(r["period"]["period_rows"] for r in per),
        period_vs_rows_per_beat=_count(_ratio_label(r["period"]["period_rows"], r["choice"]["rows_per_beat"])
                                       for r in per),
        period_vs_rows_per_beat_kept=_count(_ratio_label(r["period"]["period_rows"], r["choice"]["rows_per_beat"])
                                            for r in per if "drop" not in r),
        period_vs_raw_highlight=_count(_ratio_label(r["period"]["period_rows"], r["it_rpb"])
                                       for r in per if r.get("it_rpb")),
        period_vs_blind_rule_on_highlight_files=_count(
            _ratio_label(r["period"]["period_rows"], r["blind"]["rows_per_beat"]) for r in per if r.get("it_rpb")))
    out["rows_per_beat_used"] = _count(r["choice"]["rows_per_beat"] for r in kept)
    out["rpb_source"] = _count(r["choice"]["source"] + (" +octave" if r["choice"]["octave_fitted"] else "")
                               for r in kept)
    out["files_with_sections_at_other_rows_per_beat"] = sum(r["choice"]["by_section"] for r in kept)
    out["onset_period_suggests_ternary"] = sorted(r["item"]["name"] for r in kept if r.get("ternary_hint"))
    out["beats_per_bar_used"] = _count(r["choice"]["beats_per_bar"] for r in kept)
    bpms = np.array([r["tempo"]["median"] for r in kept]) if kept else np.zeros(1)
    out["tempo_bpm_of_kept"] = dict(min=float(bpms.min()), median=float(np.median(bpms)), max=float(bpms.max()),
                                    histogram_20bpm=_count(int(b // 20 * 20) for b in bpms))
    lags = np.array([r["check"]["lag_ms"] for r in kept]) if kept else np.zeros(1)
    ratios = np.array([r["check"]["beat_ratio"] for r in kept]) if kept else np.zeros(1)
    out["alignment_of_kept"] = dict(
        lag_ms_median=round(float(np.median(lags)), 2), lag_ms_iqr=[round(float(np.percentile(lags, 25)), 2),
                                                                   round(float(np.percentile(lags, 75)), 2)],
        beat_ratio_median=round(float(np.median(ratios)), 3),
        beat_vs_other_rows_median=round(float(np.median([r["check"]["beat_vs_other_rows"] for r in kept])), 3)
        if kept else 0,
        near_onset_median=round(float(np.median([r["check"]["beats_near_onset"] for r in kept])), 3) if kept else 0,
        random_near_onset_median=round(float(np.median([r["check"]["random_near_onset"] for r in kept])), 3)
        if kept else 0)
    out["dropped_reasons"] = _count(r["drop"].split(":")[0].split(" ")[0] for r in dropped)
    return out
