#!/usr/bin/python3
"""Checks midi_beats on small files built here: beat units and bar positions across meters, tempo changes,
the older-MMA lead-in, and the quantisation score. Run: /usr/bin/python3 scripts/corpus/test_midi_beats.py"""
import io
import os
import sys
import unittest

import mido

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import midi_beats  # noqa: E402

TPB = 480


def song(events, notes, texts=()):
    """events: (tick, MetaMessage) on track 0; notes: (tick, length, channel, note) on track 1."""
    m = mido.MidiFile(ticks_per_beat=TPB)
    meta, music = mido.MidiTrack(), mido.MidiTrack()
    m.tracks += [meta, music]
    timeline = [(t, e) for t, e in events] + [(0, mido.MetaMessage("text", text=t)) for t in texts]
    last = 0
    for t, e in sorted(timeline, key=lambda x: x[0]):
        meta.append(e.copy(time=t - last))
        last = t
    msgs = []
    for t, n, ch, note in notes:
        msgs += [(t, 1, mido.Message("note_on", channel=ch, note=note, velocity=90)),
                 (t + n, 0, mido.Message("note_off", channel=ch, note=note))]
    last = 0
    for t, _, msg in sorted(msgs, key=lambda x: (x[0], x[1])):
        music.append(msg.copy(time=t - last))
        last = t
    buf = io.BytesIO()
    m.save(file=buf)
    return midi_beats.Song(midi_beats.parse(buf.getvalue()))


def ts(n, d):
    return mido.MetaMessage("time_signature", numerator=n, denominator=d)


def tempo(bpm):
    return mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm))


class Beats(unittest.TestCase):
    def test_four_four_positions_and_times(self):
        s = song([(0, ts(4, 4)), (0, tempo(120))], [(i * TPB, TPB, 0, 60) for i in range(8)])
        b = s.beats(0, 7 * TPB)
        self.assertEqual([p for _, p in b], [1, 2, 3, 4, 1, 2, 3, 4])
        self.assertAlmostEqual(s.seconds(b[5][0]), 2.5)

    def test_compound_meter_beats_dotted_quarters(self):
        s = song([(0, ts(6, 8))], [(i * TPB // 2, TPB // 2, 0, 60) for i in range(12)])
        b = s.beats(0, 12 * TPB // 2 - 1)
        self.assertEqual([t for t, _ in b], [0, 720, 1440, 2160])
        self.assertEqual([p for _, p in b], [1, 2, 1, 2])

    def test_simple_eighths_meter_beats_eighths(self):
        s = song([(0, ts(7, 8))], [(i * TPB // 2, TPB // 2, 0, 60) for i in range(7)])
        self.assertEqual([p for _, p in s.beats(0, 6 * TPB // 2)], [1, 2, 3, 4, 5, 6, 7])

    def test_meter_change_restarts_bars(self):
        s = song([(0, ts(3, 4)), (3 * TPB, ts(2, 4))], [(i * TPB, TPB, 0, 60) for i in range(7)])
        self.assertEqual([p for _, p in s.beats(0, 6 * TPB)], [1, 2, 3, 1, 2, 1, 2])

    def test_tempo_change_moves_beat_times(self):
        s = song([(0, ts(4, 4)), (0, tempo(120)), (2 * TPB, tempo(60))], [(i * TPB, TPB, 0, 60) for i in range(4)])
        self.assertEqual([round(s.seconds(t), 6) for t, _ in s.beats(0, 3 * TPB)], [0.0, 0.5, 1.0, 2.0])

    def test_older_mma_lead_in(self):
        s = song([(0, ts(4, 4)), (0, tempo(120)), (TPB, tempo(100))],
                 [(TPB + i * TPB, TPB, 0, 60) for i in range(8)], texts=["Created by MMA. Input filename: x.mma"])
        self.assertEqual(s.bar_origin, TPB)
        self.assertEqual([p for _, p in s.beats(TPB, 8 * TPB)], [1, 2, 3, 4, 1, 2, 3, 4])

    def test_time_signature_kept_when_the_file_has_one(self):
        s = song([(0, ts(4, 4))], [(TPB + i * TPB, TPB, 9, 36) for i in range(0, 8, 4)])
        self.assertEqual(s.bar_origin, 0)

    def test_no_time_signature_bars_from_first_note_when_kick_agrees(self):
        kicks = [(TPB + i * TPB, TPB // 2, 9, 36) for i in range(0, 16, 4)]
        s = song([(0, tempo(120))], kicks + [(TPB + i * TPB, TPB // 2, 0, 72) for i in range(16)])
        self.assertEqual(s.bar_origin, TPB)
        kicks_on_default_bar = [(i * TPB, TPB // 2, 9, 36) for i in range(4, 16, 4)]
        s = song([(0, tempo(120))], kicks_on_default_bar + [(TPB + i * TPB, TPB // 2, 0, 72) for i in range(16)])
        self.assertEqual(s.bar_origin, 0)

    def test_quantisation(self):
        on_grid = [(i * TPB // 4, 50, 0, 60) for i in range(40)] + [(i * TPB // 3, 50, 0, 64) for i in range(30)]
        self.assertEqual(song([], on_grid).quantisation(), 1.0)
        off = [(i * TPB + 53, 50, 0, 60) for i in range(40)]  # 53 ticks late: 1/9 beat, off both grids
        self.assertEqual(song([], off).quantisation(), 0.0)

    def test_key_signature_with_bad_mode_is_read(self):
        m = mido.MidiFile(ticks_per_beat=TPB)
        t = mido.MidiTrack()
        m.tracks.append(t)
        t.append(mido.MetaMessage("key_signature", key="F"))
        t += [mido.Message("note_on", note=60, velocity=90), mido.Message("note_off", note=60, time=TPB)]
        buf = io.BytesIO()
        m.save(file=buf)
        data = buf.getvalue().replace(b"\xff\x59\x02\xff\x00", b"\xff\x59\x02\xff\xff")
        self.assertEqual(len(midi_beats.Song(midi_beats.parse(data)).notes), 1)


if __name__ == "__main__":
    unittest.main()
