#!/usr/bin/python3
"""Makes the MIDI part of the beat tracker's training corpus from Debian packages alone: every quantised
Standard MIDI File in the packages below (beyond the ones reserved for judging the project), rendered with
FluidSynth through two General MIDI soundfonts drawn at random (seeded) from four, with exact beats and bar
positions from the file's own tempo map and time signatures (see midi_beats.py).

Per clip NAME in OUT: NAME.flac (44.1 kHz mono 16-bit), NAME.beats (`time_s<TAB>position_in_bar`, beats only
while music plays), NAME.json (provenance, licence, meters, tempo range, quantisation score, measured lag);
LICENSES.tsv, DROPPED.tsv (what was left out and why), SUMMARY.json and, last, `.complete`. The corpus is built
in OUT.partial and renamed to OUT when whole.

--draws first|second renders only the first or the second soundfont drawn for each file (the corpus in two
halves, the same clips as the whole); without it, both.

Usage: make_midi_corpus.py [OUT] [--seed S] [--jobs J] [--draws both|first|second] [--no-install] [--replace]
"""
import argparse
import concurrent.futures
import hashlib
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import alignment  # noqa: E402
import midi_beats  # noqa: E402

# Never rendered, trained or tuned on: they judge the project.
RESERVED = {"openttd-openmsx", "planetblupi-music-midi", "fretsonfire-songs-muldjord", "fretsonfire-songs-sectoid",
            "lmms-common", "hydrogen-data", "hydrogen-drumkits"}

# Package -> licence of its MIDI files, read from /usr/share/doc/PKG/copyright (the stanza or passage that
# covers them is named); a dict maps file-name patterns to licences where files differ.
SOURCES = {
    "simutrans-data": "Artistic-1.0 (Files: *)",
    "mma": "GPL-2+ (Files: *)",
    "freedink-data": {
        r"/(1003|2|dance|insper|lively|love)\.mid$": "Zlib-style (original Dink Smallwood data pack)",
        r"/(7|12|18)\.mid$": "GPL-3+ (README-REPLACEMENTS: Joshua O'Leary)",
        r"/13\.mid$": "public domain (README-REPLACEMENTS)",
        r"/(104|105)\.mid$": "GPL-3+ or Art Libre or CC-BY-SA (README-REPLACEMENTS: Sylvain Beucler)",
    },
    "faust-common": "GPL-2+ (Files: *)",
    "pianobooster": "CC-BY (Files: music/*)",
    "pinball-table-hurd-data": "GPL-2+ (Files: * and data/hurd/freesoftwaresong.*)",
    "sfront": "BSD-3-Clause (the program's licence; examples carry no other)",
    "timidity": "GPL-2+ (Files: *)",
    "kobodeluxe-data": "GPL-2+ (sfx/*: upstream's statement quoted in copyright)",
    "liquidwar-data": "GPL-2+ (Files: *)",
}
# What apt installs for them (kobodeluxe's and liquidwar's music are in their -data packages).
INSTALL = list(SOURCES) + ["fluid-soundfont-gm", "timgm6mb-soundfont", "musescore-general-soundfont",
                           "minuet-data", "fluidsynth", "sox", "flac", "python3-mido", "python3-numpy",
                           "python3-scipy"]
SOUNDFONTS = {
    "fluidr3": ("/usr/share/sounds/sf2/FluidR3_GM.sf2", "fluid-soundfont-gm", "MIT"),
    "timgm6mb": ("/usr/share/sounds/sf2/TimGM6mb.sf2", "timgm6mb-soundfont", "GPL-2"),
    "musescore": ("/usr/share/sounds/sf3/MuseScore_General_Full.sf3", "musescore-general-soundfont",
                  "MIT (parts public domain or CC0)"),
    "generaluser": ("/usr/share/minuet/soundfonts/GeneralUser-v1.47.sf2", "minuet-data",
                    "GPL-2+3+KDEeV (Debian copyright, Files: *)"),
}
MIDI_NAME = re.compile(r"\.(mid|midi|kar|rmi|smf)(\.gz)?$", re.I)

QUANTISED = 0.90  # share of note-ons on the 16th or triplet grid
GAP_S = 3.0  # nothing sounding this long: the song is cut there into separate clips
MIN_CLIP_S = 8.0
MIN_BEATS = 8
# 64 voices, as a GM sound module of the 1990s had (the General MIDI minimum is 24): FluidSynth's 256 spend
# half the CPU on release tails nobody hears under the next notes.
POLYPHONY = 64
PRE_S = 0.25  # audio kept before the first note and after the last note ends (release)
TAIL_S = 1.0


def installed(pkg):
    r = subprocess.run(["dpkg-query", "-W", "-f=${Status}", pkg], capture_output=True, text=True)
    return "install ok installed" in r.stdout


def install(packages):
    missing = [p for p in packages if not installed(p)]
    if missing:
        print("installing", " ".join(missing), flush=True)
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        subprocess.run(["apt-get", "install", "-y", "-q", "--no-install-recommends", "-o", "DPkg::Lock::Timeout=900"]
                       + missing, check=True, env=env, stdout=subprocess.DEVNULL)


def licence_of(pkg, path):
    lic = SOURCES[pkg]
    if isinstance(lic, dict):
        for pattern, name in lic.items():
            if re.search(pattern, path):
                return name
        return "see copyright (no stanza matched)"
    return lic


def discover():
    """(package, path, smf bytes) for every MIDI file the source packages install."""
    out = []
    for pkg in SOURCES:
        assert pkg not in RESERVED
        files = subprocess.run(["dpkg", "-L", pkg], capture_output=True, text=True, check=True).stdout.split("\n")
        for path in sorted(files):
            if MIDI_NAME.search(path) and os.path.isfile(path) and not os.path.islink(path):
                data = midi_beats.read_midi_bytes(path)
                if data[:4] == b"MThd":
                    out.append((pkg, path, data))
    return out


def reserved_hashes():
    """Note-content hashes of the judging set's MIDI files that are on this machine, so that a copy of one
    shipped in another package is never rendered."""
    hashes = set()
    for pkg in RESERVED:
        if not installed(pkg):
            continue
        for path in subprocess.run(["dpkg", "-L", pkg], capture_output=True, text=True).stdout.split("\n"):
            if MIDI_NAME.search(path) and os.path.isfile(path):
                try:
                    hashes.add(midi_beats.Song(midi_beats.parse(midi_beats.read_midi_bytes(path))).note_content_hash())
                except Exception:
                    pass
    return hashes


def segments(song):
    """(first note s, last note end s) of each stretch of music between silences longer than GAP_S."""
    spans = sorted((song.seconds(a), song.seconds(b)) for a, b, _, _ in song.notes)
    out = []
    lo, hi = spans[0]
    for a, b in spans[1:]:
        if a - hi > GAP_S:
            out.append((lo, hi))
            lo, hi = a, b
        else:
            hi = max(hi, b)
    out.append((lo, hi))
    return out


def clip_name(pkg, path, sha):
    stem = re.sub(r"[^A-Za-z0-9]+", "-", MIDI_NAME.sub("", os.path.basename(path))).strip("-")
    return f"{pkg.split('-')[0]}_{stem}_{sha[:6]}"


def read_flac(path):
    raw = subprocess.run(["sox", path, "-t", "raw", "-e", "signed", "-b", "16", "-c", "1", "-"],
                         capture_output=True, check=True).stdout
    return np.frombuffer(raw, np.int16).astype(np.float32) / 32768.0


def render_source(job):
    """Renders one source file with its two soundfonts, cuts its clips, checks them. Returns (kept clips'
    records, dropped records). Writes into job['out'] (the partial corpus)."""
    out, pkg, path, data, sha, song_hash, fonts, bias, seed = (job[k] for k in (
        "out", "pkg", "path", "data", "sha", "song_hash", "fonts", "bias", "seed"))
    song = midi_beats.Song(midi_beats.parse(data))
    quant = song.quantisation()
    base = clip_name(pkg, path, sha)
    kept, dropped = [], []
    plan = []
    all_beats = [(song.seconds(t), p) for t, p in song.beats(0, max(n[1] for n in song.notes))]
    for si, (lo, hi) in enumerate(segments(song)):
        # Beats while music plays: from the first note (a beat up to 1/24 beat early still counts) to the end
        # of the last one.
        eps = 60.0 / 300 / 24
        beats = [(t, p) for t, p in all_beats if lo - eps <= t <= hi]
        if hi - lo < MIN_CLIP_S or len(beats) < MIN_BEATS:
            dropped.append((f"{base}_s{si}", pkg, path, "", f"segment too short ({hi - lo:.1f} s, {len(beats)} beats)"))
            continue
        plan.append((si, lo, hi, beats))
    if not plan:
        return kept, dropped
    with tempfile.TemporaryDirectory(prefix="midicorpus") as tmp:
        mid = os.path.join(tmp, "song.mid")
        open(mid, "wb").write(data)
        for font in fonts:
            sf_path, sf_pkg, sf_lic = SOUNDFONTS[font]
            wav = os.path.join(tmp, font + ".wav")
            subprocess.run(["fluidsynth", "-ni", "-q", "-o", "synth.dynamic-sample-loading=1", "-o",
                            f"synth.polyphony={POLYPHONY}", "-F", wav, "-T", "wav",
                            "-r", "44100", sf_path, mid], check=True, capture_output=True)
            full_s = float(subprocess.run(["soxi", "-D", wav], capture_output=True, text=True, check=True).stdout)
            for k, (si, lo, hi, beats) in enumerate(plan):
                name = f"{base}_s{si}_{font}" if len(plan) > 1 or si else f"{base}_{font}"
                start = max(0.0, lo - PRE_S)
                nxt = plan[k + 1][1] if k + 1 < len(plan) else full_s
                end = min(full_s, hi + TAIL_S, max(hi, nxt - PRE_S))
                flac_tmp = os.path.join(out, name + ".flac.tmp.flac")
                # -R: the same dither on every run (reproducible); peaks at -1 dBFS.
                subprocess.run(["sox", "-R", wav, "-b", "16", "-c", "1", flac_tmp, "trim", f"{start:.6f}",
                                f"={end:.6f}", "gain", "-n", "-1"], check=True, capture_output=True)
                rel = [(t - start, p) for t, p in beats]
                x = read_flac(flac_tmp)
                al = alignment.check(x, [t for t, _ in rel], seed=seed, bias_s=bias)
                if not alignment.passes(al):
                    os.remove(flac_tmp)
                    dropped.append((name, pkg, path, font, "alignment: " + alignment.describe(al)))
                    continue
                tempos = song.tempo_map()
                seg_tempos = [b for a, b in tempos if a <= hi] or [tempos[0][1]]
                # Tempo of the beats themselves (dotted quarters in 6/8): from the beat spacing.
                spacing = np.diff([t for t, _ in rel])
                meta = {
                    "package": pkg, "file": path, "sha256": sha, "note_content_sha256": song_hash,
                    "licence": licence_of(pkg, path), "copyright": f"/usr/share/doc/{pkg}/copyright",
                    "soundfont": {"name": font, "file": sf_path, "package": sf_pkg, "licence": sf_lic},
                    "renderer": f"fluidsynth 44.1 kHz, {POLYPHONY} voices, mono mix, peak -1 dBFS",
                    "meters": [[round(t - start, 4), m] for t, m in song.meters() if t <= hi],
                    "meter_from_file": song.meter_from_file,
                    "bars_from": song.bar_origin_reason,
                    "beat_unit": "denominator note; dotted quarter in 6/8, 9/8, 12/8",
                    "tempo_qpm_range": [round(min(seg_tempos), 2), round(max(seg_tempos), 2)],
                    "beat_bpm_range": [round(60 / float(np.max(spacing)), 2), round(60 / float(np.min(spacing)), 2)],
                    "tempo_map_qpm": [[round(t - start, 4), round(q, 3)] for t, q in tempos if t <= hi][:200],
                    "quantisation": round(quant, 4),
                    "clip_start_in_song_s": round(start, 4), "clip_end_in_song_s": round(end, 4),
                    "segment": si, "duration_s": round(len(x) / 44100, 3), "n_beats": len(rel),
                    "alignment": {"lag_ms": round(1000 * al["lag_s"], 1), "detector_bias_ms": round(1000 * bias, 1),
                                  "strength_ratio": round(al["strength_ratio"], 3),
                                  "hit_beats": round(al["hit_beats"], 3), "hit_random": round(al["hit_random"], 3)},
                }
                with open(os.path.join(out, name + ".beats.tmp"), "w") as f:
                    f.writelines(f"{t:.4f}\t{p}\n" for t, p in rel)
                with open(os.path.join(out, name + ".json.tmp"), "w") as f:
                    json.dump(meta, f, indent=1)
                os.replace(flac_tmp, os.path.join(out, name + ".flac"))
                os.replace(os.path.join(out, name + ".beats.tmp"), os.path.join(out, name + ".beats"))
                os.replace(os.path.join(out, name + ".json.tmp"), os.path.join(out, name + ".json"))
                kept.append((name, meta))
    return kept, dropped


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", nargs="?", default="/work/corpus/midi")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--draws", choices=("both", "first", "second"), default="both")
    ap.add_argument("--no-install", action="store_true")
    ap.add_argument("--replace", action="store_true", help="replace OUT if it exists")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    repo = subprocess.run(["git", "-C", os.path.dirname(os.path.abspath(__file__)), "rev-parse", "--show-toplevel"],
                          capture_output=True, text=True).stdout.strip()
    if repo and (out + "/").startswith(repo + "/"):
        sys.exit(f"make_midi_corpus: {out} is inside the repository {repo}; the corpus is never committed")
    if os.path.exists(out) and not a.replace:
        sys.exit(f"make_midi_corpus: {out} exists (pass --replace)")
    os.nice(max(0, 15 - os.nice(0)))
    t0, c0 = time.time(), os.times()
    if not a.no_install:
        install(INSTALL)
    partial = out + ".partial"
    shutil.rmtree(partial, ignore_errors=True)
    os.makedirs(partial)
    bias = alignment.detector_bias_s()
    forbidden = reserved_hashes()
    seen_bytes, seen_songs = {}, {}
    jobs, dropped = [], []
    for pkg, path, data in discover():
        sha = hashlib.sha256(data).hexdigest()
        if sha in seen_bytes:
            dropped.append(("", pkg, path, "", f"duplicate of {seen_bytes[sha]}"))
            continue
        seen_bytes[sha] = path
        try:
            song = midi_beats.Song(midi_beats.parse(data))
        except Exception as e:  # a file mido or the SMF rules reject: left out, said why
            dropped.append(("", pkg, path, "", f"unreadable: {type(e).__name__}: {e}"))
            continue
        song_hash = song.note_content_hash()
        if song_hash in forbidden:
            dropped.append(("", pkg, path, "", "same notes as a reserved (judging) file"))
            continue
        if song_hash in seen_songs:
            dropped.append(("", pkg, path, "", f"same notes as {seen_songs[song_hash]}"))
            continue
        seen_songs[song_hash] = path
        q = song.quantisation()
        if q < QUANTISED:
            dropped.append(("", pkg, path, "", f"not quantised ({100 * q:.0f} % of notes on the grid)"))
            continue
        # Two soundfonts per file, drawn from the file's content and the seed (not from the order of files).
        fonts = random.Random(f"{a.seed}:{sha}").sample(sorted(SOUNDFONTS), 2)
        fonts = {"both": fonts, "first": fonts[:1], "second": fonts[1:]}[a.draws]
        jobs.append({"out": partial, "pkg": pkg, "path": path, "data": data, "sha": sha, "song_hash": song_hash,
                     "fonts": fonts, "bias": bias, "seed": int(sha[:8], 16),
                     "duration": song.seconds(max(n[1] for n in song.notes))})
    # Longest first: the two workers end together.
    jobs.sort(key=lambda j: -j["duration"])
    print(f"{len(jobs)} quantised files to render, {len(dropped)} left out before rendering", flush=True)
    kept = []
    with concurrent.futures.ProcessPoolExecutor(a.jobs) as ex:
        for k, d in ex.map(render_source, jobs):
            kept += k
            dropped += d
            print(f"  {len(kept)} clips kept, {len(dropped)} dropped", flush=True)
    kept.sort()
    with open(os.path.join(partial, "LICENSES.tsv"), "w") as f:
        f.write("clip\tpackage\tfile\tlicence\tsoundfont\tsoundfont_package\tsoundfont_licence\n")
        for name, m in kept:
            s = m["soundfont"]
            f.write(f"{name}\t{m['package']}\t{m['file']}\t{m['licence']}\t{os.path.basename(s['file'])}\t"
                    f"{s['package']}\t{s['licence']}\n")
    with open(os.path.join(partial, "DROPPED.tsv"), "w") as f:
        f.write("clip\tpackage\tfile\tsoundfont\treason\n")
        for row in sorted(dropped, key=lambda r: (r[1], r[2], r[0])):
            f.write("\t".join(row) + "\n")
    c1 = os.times()
    per_font = {}
    for _, m in kept:
        per_font.setdefault(m["soundfont"]["name"], []).append(m["alignment"]["lag_ms"])
    summary = {
        "clips": len(kept), "hours": round(sum(m["duration_s"] for _, m in kept) / 3600, 3),
        "source_files": len({m["sha256"] for _, m in kept}),
        "dropped": len(dropped), "detector_bias_ms": round(1000 * bias, 1),
        "lag_ms_median_by_soundfont": {k: float(np.median(v)) for k, v in sorted(per_font.items())},
        "clips_by_soundfont": {k: len(v) for k, v in sorted(per_font.items())},
        "wall_s": round(time.time() - t0, 1),
        "cpu_s": round(c1.user + c1.system + c1.children_user + c1.children_system
                       - c0.user - c0.system - c0.children_user - c0.children_system, 1),
        "seed": a.seed, "draws": a.draws,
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
