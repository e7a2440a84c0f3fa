"""Beat times from a Standard MIDI File's own tempo map and time signatures, and the score that says whether
the file is quantised (its notes sit on the grid those beats describe) or a free performance.

A beat is the time signature's denominator note, except in compound meters (6/8, 9/8, 12/8), where it is
the dotted quarter; bars restart at every time-signature event (that is where MIDI puts them), and a file
without one is in 4/4 (the SMF default).
"""
import bisect
import gzip
import hashlib
import io
import re

import mido

COMPOUND = {6, 9, 12}
GRID_TOLERANCE = 1.0 / 24.0  # of a quarter note


def read_midi_bytes(path):
    data = open(path, "rb").read()
    if path.endswith(".gz"):
        data = gzip.decompress(data)
    if data[:4] == b"RIFF" and data[8:12] == b"RMID":  # RIFF MIDI: the SMF is the "data" chunk
        i = data.find(b"MThd")
        data = data[i:] if i >= 0 else b""
    return data


def parse(data):
    """mido.MidiFile of SMF bytes. Key signatures with an invalid mode byte (some files write 255), which
    mido refuses and players ignore, are read as major: they say nothing about beats."""
    data = re.sub(rb"\xff\x59\x02([\x00-\xff])[\x02-\xff]", lambda m: b"\xff\x59\x02" + m.group(1) + b"\x00", data)
    return mido.MidiFile(file=io.BytesIO(data))


class Song:
    """Notes, tempo map and meters of one SMF, all in ticks, with tick -> seconds."""

    def __init__(self, midi):
        if midi.type == 2:
            raise ValueError("SMF type 2 (independent sequences) has no single timeline")
        self.tpb = midi.ticks_per_beat
        if self.tpb <= 0:
            raise ValueError("SMPTE time division")
        tempos, sigs, notes, self.texts = [], [], [], []
        for track in midi.tracks:
            tick = 0
            open_notes = {}
            for msg in track:
                tick += msg.time
                if msg.type == "set_tempo":
                    tempos.append((tick, msg.tempo))
                elif msg.type == "time_signature":
                    sigs.append((tick, msg.numerator, msg.denominator))
                elif msg.type == "text":
                    self.texts.append(msg.text)
                elif msg.type == "note_on" and msg.velocity > 0:
                    key = (msg.channel, msg.note)
                    if key in open_notes:  # a retrigger ends the sounding note
                        start = open_notes.pop(key)
                        notes.append((start, tick, msg.channel, msg.note))
                    open_notes[key] = tick
                elif msg.type in ("note_off", "note_on"):
                    key = (msg.channel, msg.note)
                    if key in open_notes:
                        notes.append((open_notes.pop(key), tick, msg.channel, msg.note))
            for (ch, note), start in open_notes.items():  # never released: sounds to the track's end
                notes.append((start, tick, ch, note))
        if not notes:
            raise ValueError("no notes")
        tempos.sort(key=lambda t: t[0])
        if not tempos or tempos[0][0] > 0:
            tempos.insert(0, (0, 500000))
        # One tempo per tick (the last one written wins, as in a sequencer).
        self.tempos = list({t: v for t, v in tempos}.items())
        self.tempos.sort()
        self._seg = []  # (tick, seconds at tick, seconds per tick)
        sec = 0.0
        for i, (t, us) in enumerate(self.tempos):
            if i:
                pt, ps, pspt = self._seg[-1]
                sec = ps + (t - pt) * pspt
            self._seg.append((t, sec, us / 1e6 / self.tpb))
        self._seg_ticks = [t for t, _, _ in self._seg]
        sigs.sort(key=lambda s: s[0])
        sigs = list({t: (n, d) for t, n, d in sigs}.items())
        sigs.sort()
        self.meter_from_file = bool(sigs)
        if not sigs or sigs[0][0] > 0:
            sigs.insert(0, (0, (4, 4)))
        self.sigs = [(t, n, d) for t, (n, d) in sigs]
        notes.sort()
        self.notes = notes
        self.bar_origin, self.bar_origin_reason = self._bar_origin()

    def seconds(self, tick):
        t, s, spt = self._seg[max(0, bisect.bisect_right(self._seg_ticks, tick) - 1)]
        return s + (tick - t) * spt

    def quantisation(self):
        """Share of note-ons within 1/24 quarter of the 16th or the eighth-triplet grid."""
        on = 0
        for start, _, _, _ in self.notes:
            q = start / self.tpb  # in quarters
            near16 = abs(q * 4 - round(q * 4)) / 4
            near3 = abs(q * 3 - round(q * 3)) / 3
            on += min(near16, near3) <= GRID_TOLERANCE + 1e-9
        return on / len(self.notes)

    def _step(self, num, den):
        """(ticks per beat, beats per bar) of a meter."""
        if den == 8 and num in COMPOUND:
            return 1.5 * self.tpb, num // 3
        return 4.0 * self.tpb / den, num

    def beats(self, first_tick, last_tick):
        """(tick, position in bar) of every beat from first_tick to last_tick (ticks, inclusive)."""
        out = []
        for i, (t0, num, den) in enumerate(self.sigs):
            t1 = self.sigs[i + 1][0] if i + 1 < len(self.sigs) else last_tick + 1
            step, per_bar = self._step(num, den)
            shift = round((self.bar_origin - t0) / step) if i == 0 else 0
            k = 0
            while t0 + k * step < t1 - 1e-6:
                tick = t0 + k * step
                if first_tick - 1e-6 <= tick <= last_tick + 1e-6:
                    out.append((tick, (k - shift) % per_bar + 1))
                k += 1
        return out

    def downbeat_evidence(self, origin):
        """Kick drums and bass notes (below E3) that start on each position of the bar, with bars from
        origin (in the first meter): where a song's bass and kick fall most is where its bars begin."""
        t0, num, den = self.sigs[0]
        step, per_bar = self._step(num, den)
        end = self.sigs[1][0] if len(self.sigs) > 1 else float("inf")
        counts = [0] * per_bar
        for start, _, ch, note in self.notes:
            if start >= end:
                break
            k = (start - origin) / step
            if abs(k - round(k)) * step > self.tpb * GRID_TOLERANCE:
                continue
            if (ch == 9 and note in (35, 36)) or (ch != 9 and note < 52):
                counts[round(k) % per_bar] += 1
        return counts

    def _bar_origin(self):
        """Where bar 1 begins: at the time signature, except in two kinds of file whose time signature is
        a beat early or absent.
        - Older MMA (the example files `mma` ships) wrote its songs after one beat of lead-in at 120 bpm,
          with the time signature at 0: their first note is exactly one quarter in (today's MMA renders the
          same charts from 0). Bars start there.
        - A file without any time signature whose first note is on a later beat of the first bar: its bars
          start at the first note unless its bass and kick fall more on the beat the default bar puts first.
        """
        if (any("Created by MMA" in t for t in self.texts) and self.notes[0][0] == self.tpb
                and self.tempos[0] == (0, 500000) and self.sigs[0][0] == 0):
            return self.tpb, "older MMA's one-beat lead-in: bars from the first note"
        if not self.meter_from_file:
            first = self.notes[0][0]
            step, per_bar = self._step(4, 4)
            k = first / step
            if abs(k - round(k)) * step <= self.tpb * GRID_TOLERANCE and round(k) % per_bar:
                at_note = self.downbeat_evidence(round(k) * step)
                if at_note[0] >= at_note[(-round(k)) % per_bar] and at_note[0] > 0:
                    return round(k) * step, "no time signature: bars from the first note (bass and kick agree)"
        return self.sigs[0][0], "time signature"

    def note_content_hash(self):
        """Two files that play the same notes at the same times are one song (lyrics, names and track
        layout aside)."""
        h = hashlib.sha256()
        for start, end, ch, note in sorted(self.notes):
            h.update(f"{round(self.seconds(start), 3)},{round(self.seconds(end), 3)},{ch == 9},{note};".encode())
        return h.hexdigest()

    def meters(self):
        return [(self.seconds(t), f"{n}/{d}") for t, n, d in self.sigs]

    def tempo_map(self):
        return [(self.seconds(t), 60e6 / us) for t, us in self.tempos]
