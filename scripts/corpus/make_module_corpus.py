#!/usr/bin/python3
"""Builds the tracker-module half of the beat tracker's training corpus from Debian packages.

Installs the game-data packages that carry MOD/XM/IT/S3M music, finds the modules in them, renders each with
libopenmpt (render_module.cpp logs the exact sample at which every row starts), turns rows into beats and
downbeats with the metrical rule of metrical_rule.py, checks each clip against its own onsets, and writes

    OUT/NAME.flac   44.1 kHz mono 16-bit
    OUT/NAME.beats  time_s<TAB>position_in_bar (1 = downbeat), only while music plays
    OUT/NAME.json   provenance, licence, rule, tempo range, alignment check
    OUT/LICENSES.tsv, OUT/DROPPED.tsv, OUT/SUMMARY.json, OUT/.complete

Usage: /usr/bin/python3 scripts/corpus/make_module_corpus.py [OUT] [--jobs 2] [--skip-install] [--limit N]
OUT defaults to /work/corpus/modules and may not be inside the repository (the audio is never committed).
"""
import argparse
import concurrent.futures as cf
import fnmatch
import gzip
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import metrical_rule  # noqa: E402
import onset_check  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SR = 44100

# From docs/training-corpus-survey.md (module-carrying packages of Debian 12 main). gfxboot-themes is left out:
# its 15 modules are copies of one MOD.
PACKAGES = """ironseed-data pingus-data pekka-kana-2-data tecnoballz-data heroes-sound-tracks biniax2-data gl-117-data
freedroid-data flobopuyo bomberclone-data pachi-data rafkill-data circuslinux-data madbomber-data open-invaders-data
gemdropx clanlib-doc bb penguin-command vodovod tuxmath-data ri-li-data njam-data solarwolf dodgindiamond2 bugsquish
sludge-doc monsterz-data criticalmass-data vectoroids fb-music-high ceferino-data vor gambas3-examples tomatoes-data
gweled ballz-data redeclipse-data cuyo-data black-box gltron pathogen""".split()
# Reserved for judging the project (see the survey): never rendered, whatever the list above says.
RESERVED = re.compile(r"^(openttd-openmsx|planetblupi-.*|fretsonfire-.*|lmms-common|hydrogen-data|hydrogen-drumkits)$")
# A package whose download alone is this large is skipped (redeclipse-data: 862 MB for one module).
MAX_DOWNLOAD_BYTES = 200 * 1024 * 1024

MODULE_EXT = ("mod", "xm", "it", "s3m", "mptm", "669", "mtm", "med", "stm", "ult", "far", "okt", "umx")
FILE_SAYS_MODULE = re.compile(r"module|tracker|sound data", re.I)

UNSTATED = "not stated (the Files: stanza names a copyright holder but no licence)"
# Licences that are no licence: such clips are left out (their stanzas in Debian's copyright files give no terms).
UNCLEAR_LICENCE = re.compile(r"^(not stated|unknown|Used with permission)", re.I)
LICENCE_NAMES = {"GPL-2.0+": "GPL-2+", "GPL-2.0": "GPL-2", "GPL-3.0+": "GPL-3+", "ZLib": "Zlib",
                 "public-domain": "public domain", "LGPL-2": "LGPL-2", "BSD-3": "BSD-3-Clause"}

MIN_MUSIC_S = 20.0       # shorter pieces are jingles
MAX_LAG_MS = 30.0        # render-logged rows that far from the onsets are not trusted
MIN_BEAT_RATIO = 1.25    # onset strength at beats / anywhere in the music; below: the grid does not fit


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


# ---------------------------------------------------------------------------------------------------------
# packages, files, licences

def installed(pkg):
    r = run(["dpkg-query", "-W", "-f=${Status} ${Version}", pkg])
    return r.returncode == 0 and "install ok installed" in r.stdout


def package_version(pkg):
    return run(["dpkg-query", "-W", "-f=${Version}", pkg]).stdout.strip()


def download_size(pkg):
    r = run(["apt-cache", "show", "--no-all-versions", pkg])
    m = re.search(r"^Size: (\d+)", r.stdout, re.M)
    return int(m.group(1)) if m else None


def install_packages(pkgs, skipped):
    apt = ["apt-get", "install", "-y", "-q", "--no-install-recommends", "-o", "DPkg::Lock::Timeout=900"]
    if os.geteuid() != 0:
        apt = ["sudo"] + apt
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    todo = []
    for p in pkgs:
        if installed(p):
            continue
        size = download_size(p)
        if size is None:
            skipped[p] = "not in the archive"
        elif size > MAX_DOWNLOAD_BYTES:
            skipped[p] = f"download too large ({size / 1e6:.0f} MB)"
        else:
            todo.append(p)
    if not todo:
        return
    log(f"installing {len(todo)} packages")
    if subprocess.run(apt + todo, env=env, stdout=subprocess.DEVNULL).returncode == 0:
        return
    for p in todo:  # one failed: install the rest one by one and skip the failures
        if not installed(p) and subprocess.run(apt + [p], env=env, stdout=subprocess.DEVNULL).returncode != 0:
            skipped[p] = "apt-get install failed"


def licence_of(pkg, path):
    """Licence of one file of a package, from /usr/share/doc/PKG/copyright: the DEP-5 stanza whose Files:
    pattern matches the file (by its trailing path components), else the catch-all stanza, else a phrase match."""
    cfile = f"/usr/share/doc/{pkg}/copyright"
    try:
        text = open(cfile, encoding="utf-8", errors="replace").read()
    except OSError:
        return "unknown (no copyright file)", "none"
    if re.match(r"\s*Format:", text):
        best, best_score = None, -1
        for stanza in re.split(r"\n\s*\n", text):
            fm = re.search(r"^Files:\s*(.*(?:\n[ \t]+.*)*)", stanza, re.M)
            lm = re.search(r"^License:\s*(.+)", stanza, re.M)
            if not fm:
                continue
            lic = lm.group(1).strip() if lm else UNSTATED
            for pat in fm.group(1).split():
                score = -1
                if pat == "*":
                    score = 0
                else:
                    parts = path.strip("/").split("/")
                    for k in range(1, len(parts) + 1):
                        if fnmatch.fnmatch("/".join(parts[-k:]), pat):
                            score = 10 + len(pat)
                            break
                    if score < 0 and os.path.basename(pat) and fnmatch.fnmatch(parts[-1], os.path.basename(pat)) \
                            and "*" not in os.path.basename(pat):
                        score = 5
                if score > best_score or (score == best_score and score >= 0):  # later stanzas win ties (DEP-5)
                    best, best_score = lic, score
        if best:
            return best, ("DEP-5 Files: *" if best_score == 0 else "DEP-5 stanza matching the file")
    phrases = [
        (r"GNU General Public License.{0,200}?version 3.{0,80}?(any later|later version)", "GPL-3+"),
        (r"GNU General Public License.{0,200}?version 2.{0,80}?(any later|later version)", "GPL-2+"),
        (r"GNU Lesser General Public License|GNU Library General Public", "LGPL"),
        (r"GNU General Public License.{0,200}?version 3", "GPL-3"),
        (r"GNU General Public License.{0,200}?version 2", "GPL-2"),
        (r"/usr/share/common-licenses/GPL-3", "GPL-3"),
        (r"/usr/share/common-licenses/GPL-2|/usr/share/common-licenses/GPL\b", "GPL-2"),
        (r"Creative Commons Attribution[- ]Share[- ]?Alike", "CC-BY-SA"),
        (r"Creative Commons Attribution", "CC-BY"),
        (r"public domain", "public domain"),
        (r"zlib|Permission is granted to anyone to use this software for any purpose", "Zlib"),
        (r"Artistic", "Artistic"),
        (r"BSD|Redistribution and use in source and binary forms", "BSD"),
        (r"Permission is hereby granted, free of charge", "MIT"),
    ]
    flat = re.sub(r"\s+", " ", text)
    for rx, name in phrases:
        if re.search(rx, flat, re.I | re.S):
            return name, "phrase in the (non-DEP-5) copyright file"
    return "unknown (see copyright file)", "none"


def find_modules(pkg, render_bin, src_dir):
    """Module files of one package: extension, then `file` and a libopenmpt probe (both must agree: `.mod` and
    `.it` also name Fortran modules, 3D models and Italian documentation). Gzipped modules are unpacked."""
    r = run(["dpkg", "-L", pkg])
    found = []
    for path in r.stdout.split("\n"):
        low = path.lower()
        gz = low.endswith(".gz")
        stem = low[:-3] if gz else low
        if not os.path.isfile(path) or "." not in os.path.basename(stem):
            continue
        if stem.rsplit(".", 1)[1] not in MODULE_EXT:
            continue
        if gz:
            data = gzip.open(path).read()
        else:
            data = open(path, "rb").read()
        sha = hashlib.sha256(data).hexdigest()
        ext = stem.rsplit(".", 1)[1]
        local = os.path.join(src_dir, f"{sha[:16]}.{ext}")
        if not os.path.exists(local):
            with open(local + ".part", "wb") as f:
                f.write(data)
            os.rename(local + ".part", local)
        what = run(["file", "-b", local]).stdout.strip()
        probe = run([render_bin, "--probe", local])
        ok = probe.returncode == 0 and FILE_SAYS_MODULE.search(what)
        m = re.search(r"^num_subsongs\t(\d+)", probe.stdout, re.M)
        found.append(dict(package=pkg, path=path, gzipped=gz, sha256=sha, local=local, ext=ext, file=what,
                          probe=probe.stdout.strip() or probe.stderr.strip(), is_module=bool(ok),
                          num_subsongs=int(m.group(1)) if m else 1, subsong=0))
    return found


def clip_name(pkg, path, taken, suffix=""):
    base = os.path.basename(path)
    base = re.sub(r"\.gz$", "", base, flags=re.I)
    base = re.sub(r"\.[^.]+$", "", base)
    name = re.sub(r"[^a-z0-9]+", "_", f"{pkg.replace('-data', '')}_{base}{suffix}".lower()).strip("_")
    cand, k = name, 2
    while cand in taken:
        cand, k = f"{name}_{k}", k + 1
    taken.add(cand)
    return cand


# ---------------------------------------------------------------------------------------------------------
# one clip: render (cached), derive beats, check

def read_audio(flac):
    raw = subprocess.run(["sox", flac, "-t", "raw", "-e", "signed", "-b", "16", "-c", "1", "-"],
                         stdout=subprocess.PIPE, check=True).stdout
    return np.frombuffer(raw, dtype="<i2").astype(np.float32) / 32768.0


def read_rows(path):
    a = np.loadtxt(path, dtype=np.int64, comments="#", ndmin=2)
    return a  # sample, order, pattern, row, speed, tempo


def render(item, work, render_bin, max_seconds):
    stem = os.path.join(work, item["sha256"][:16] + (f"_s{item['subsong']}" if item["subsong"] else ""))
    flac, rows, meta = stem + ".flac", stem + ".rows", stem + ".meta"
    if not (os.path.exists(flac) and os.path.exists(rows) and os.path.exists(meta)):
        t0 = time.process_time()
        r = subprocess.run([render_bin, item["local"], flac, rows, "--max-seconds", str(max_seconds),
                            "--subsong", str(item["subsong"])],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            return None, r.stderr.strip()
        with open(meta + ".part", "w") as f:
            f.write(r.stdout)
        os.rename(meta + ".part", meta)
    facts = {}
    for line in open(meta):
        if "\t" in line:
            k, v = line.rstrip("\n").split("\t", 1)
            facts[k] = v
    return (flac, rows, facts), None


def process(item, work, render_bin, max_seconds, bias_ms):
    t0 = os.times()
    res, err = render(item, work, render_bin, max_seconds)
    out = dict(item=item)
    if res is None:
        out["drop"] = f"render failed: {err}"
        return out
    flac, rows_path, facts = res
    audio = read_audio(flac)
    rows = read_rows(rows_path)
    env_cache = flac[:-5] + ".onsets.npy"
    if os.path.exists(env_cache) and os.path.getmtime(env_cache) >= os.path.getmtime(flac):
        env = np.load(env_cache)
    else:
        env = onset_check.onset_envelope(audio, SR)
        np.save(env_cache + ".part.npy", env)
        os.rename(env_cache + ".part.npy", env_cache)
    pattern_rows = {}
    for kv in facts.get("pattern_rows", "").split(","):
        if ":" in kv:
            p, n = kv.split(":")
            pattern_rows[int(p)] = int(n)
    it_rpb = int(facts["it_rows_per_beat"]) if "it_rows_per_beat" in facts else None
    it_rpm = int(facts["it_rows_per_measure"]) if "it_rows_per_measure" in facts else None

    music_start, music_end = onset_check.music_span(audio, SR)
    grid = metrical_rule.Grid(rows, pattern_rows, SR, len(audio))
    choice = metrical_rule.choose(grid, it_rpb, it_rpm)
    beats, positions = grid.beats(choice["rows_per_beat"], choice["beats_per_bar"])

    inside = (beats >= music_start - 0.025) & (beats <= music_end)
    beats, positions = beats[inside], positions[inside]
    check = onset_check.check(env, SR, beats, grid.row_times(), music_start, music_end, bias_ms)
    period = onset_check.row_periodicity(env, SR, grid, check["lag_ms_raw"])
    tempo = grid.beat_tempo_range(choice["rows_per_beat"], beats)
    # Strongest onsets every 3 or 6 rows while the beat is a power-of-two row count: possibly a compound or
    # triplet metre that only the IT highlight could say (a hint for the trainer, not acted on).
    ternary = period["period_rows"] in (3, 6) and choice["rows_per_beat"] % 3 != 0

    # What the rule would say without the highlight, for its validation on the files that have one.
    blind = metrical_rule.choose(grid, None, None)

    ru = os.times()
    out.update(
        facts=facts, flac=flac, rows_path=rows_path, beats=beats.tolist(), positions=positions.tolist(),
        music_start=music_start, music_end=music_end, duration=len(audio) / SR, choice=choice, blind=blind,
        check=check, period=period, tempo=tempo, it_rpb=it_rpb, it_rpm=it_rpm, ternary_hint=ternary,
        cpu_s=(ru.children_user + ru.children_system + ru.user + ru.system)
        - (t0.children_user + t0.children_system + t0.user + t0.system))
    music = music_end - music_start
    if music < MIN_MUSIC_S:
        out["drop"] = f"jingle: {music:.1f} s of music"
    elif len(beats) < 8:
        out["drop"] = f"only {len(beats)} beats"
    elif abs(check["lag_ms"]) > MAX_LAG_MS:
        out["drop"] = f"lag {check['lag_ms']:+.1f} ms"
    elif check["beat_ratio"] < MIN_BEAT_RATIO:
        out["drop"] = f"weak beats: onset strength at beats {check['beat_ratio']:.2f}x the music's mean"
    return out


# ---------------------------------------------------------------------------------------------------------
# writing

def write_atomic(path, text):
    with open(path + ".part", "w") as f:
        f.write(text)
    os.rename(path + ".part", path)


def write_clip(out_dir, name, res, licence, lic_how, version):
    item, facts, choice = res["item"], res["facts"], res["choice"]
    dst = os.path.join(out_dir, name + ".flac")
    if os.path.exists(dst + ".part"):
        os.remove(dst + ".part")
    try:
        os.link(res["flac"], dst + ".part")
    except OSError:
        shutil.copyfile(res["flac"], dst + ".part")
    os.replace(dst + ".part", dst)
    write_atomic(os.path.join(out_dir, name + ".beats"),
                 "".join(f"{t:.4f}\t{p}\n" for t, p in zip(res["beats"], res["positions"])))
    meta = {
        "source": f"{item['package']} {version}: {item['path']}",
        "package": item["package"], "package_version": version, "path_in_package": item["path"],
        "gzipped_in_package": item["gzipped"], "sha256": item["sha256"],
        "license": licence, "license_from": f"/usr/share/doc/{item['package']}/copyright ({lic_how})",
        "format": facts.get("type"), "format_long": facts.get("type_long"), "tracker": facts.get("tracker"),
        "title": facts.get("title"), "subsong": int(facts.get("subsong", 0)),
        "num_subsongs": int(facts.get("num_subsongs", 1)),
        "duration_s": round(res["duration"], 3), "capped_at_6_min": facts.get("capped") == "1",
        "music_start_s": round(res["music_start"], 3), "music_end_s": round(res["music_end"], 3),
        "n_beats": len(res["beats"]),
        "rows_per_beat": choice["rows_per_beat"], "rows_per_beat_how": choice["rpb_how"],
        "beats_per_bar": choice["beats_per_bar"], "rows_per_bar": choice["rows_per_bar"],
        "beats_per_bar_how": choice["bpb_how"],
        "it_highlight": ({"rows_per_beat": res["it_rpb"], "rows_per_measure": res["it_rpm"]}
                         if res["it_rpb"] is not None else None),
        "tempo_bpm": res["tempo"],
        "strongest_onset_period_rows": res["period"]["period_rows"],
        "onset_period_suggests_ternary": res["ternary_hint"],
        "seconds_by_rows_per_beat": choice["seconds_by_rows_per_beat"],
        "check": res["check"],
        "render": "render_module (libopenmpt %s, 44100 Hz mono float, repeat count 0, default interpolation, "
                  "one frame per read; row starts logged from order/pattern/row changes); peak scaled to -1 dBFS "
                  "(gain %s); 16-bit FLAC" % (libopenmpt_version(), facts.get("gain")),
        "how_beats_were_derived": (
            "A beat at every row whose index in its pattern is a multiple of rows_per_beat, at the sample where "
            "libopenmpt started rendering that row; position_in_bar counts beats from each row that is a multiple "
            "of rows_per_bar (pattern starts are bar starts). Beats kept only from the first audible 50 ms frame "
            "to the last (RMS above -45 dB of the loud frames)."),
    }
    write_atomic(os.path.join(out_dir, name + ".json"), json.dumps(meta, indent=1) + "\n")


_LIBOPENMPT = None


def libopenmpt_version():
    global _LIBOPENMPT
    if _LIBOPENMPT is None:
        _LIBOPENMPT = package_version("libopenmpt0") or "?"
    return _LIBOPENMPT


def build_renderer(work):
    src = os.path.join(HERE, "render_module.cpp")
    binp = os.path.join(work, "render_module")
    if not os.path.exists(binp) or os.path.getmtime(binp) < os.path.getmtime(src):
        flags = run(["pkg-config", "--cflags", "--libs", "libopenmpt", "sndfile"])
        if flags.returncode != 0:
            sys.exit("make_module_corpus: pkg-config cannot find libopenmpt/sndfile (apt-get install libopenmpt-dev "
                     "libsndfile1-dev)")
        cmd = ["g++", "-O2", "-std=c++17", "-o", binp + ".part", src] + flags.stdout.split()
        if subprocess.run(cmd).returncode != 0:
            sys.exit("make_module_corpus: compiling render_module.cpp failed")
        os.rename(binp + ".part", binp)
    return binp


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", nargs="?", default="/work/corpus/modules")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--skip-install", action="store_true")
    ap.add_argument("--limit", type=int, default=0, help="process only the first N modules (testing)")
    ap.add_argument("--max-seconds", type=float, default=360.0)
    ap.add_argument("--no-subsongs", dest="subsongs", action="store_false",
                    help="render only the default (first) subsong of each module")
    args = ap.parse_args()

    out_dir = os.path.realpath(args.out)
    if out_dir == REPO or out_dir.startswith(REPO + os.sep):
        print(f"make_module_corpus: {out_dir} is inside the repository; the corpus is never committed",
              file=sys.stderr)
        sys.exit(2)
    os.nice(15)
    wall0, cpu0 = time.time(), os.times()
    work = os.path.join(out_dir, "_work")
    src_dir = os.path.join(work, "src")
    os.makedirs(src_dir, exist_ok=True)
    # A rebuild replaces each clip atomically (its .json last) and leaves an earlier build's .complete in place
    # until it rewrites it, so a corpus in use stays usable while it is improved.
    complete = os.path.join(out_dir, ".complete")

    skipped = {}
    pkgs = [p for p in PACKAGES if not RESERVED.match(p)]
    if not args.skip_install:
        install_packages(pkgs, skipped)
    render_bin = build_renderer(work)
    bias_ms = onset_check.detector_bias_ms(SR)
    log(f"onset detector bias on clicks: {bias_ms:+.2f} ms")

    items, seen, not_modules = [], {}, []
    for p in pkgs:
        if p in skipped or not installed(p):
            skipped.setdefault(p, "not installed")
            continue
        for it in find_modules(p, render_bin, src_dir):
            if not it["is_module"]:
                not_modules.append(it)
            elif it["sha256"] in seen:
                seen[it["sha256"]]["duplicates"].append(f"{p}:{it['path']}")
            else:
                it["duplicates"] = []
                seen[it["sha256"]] = it
                items.append(it)
    n_modules = len(items)
    # Further subsongs (separate tunes sharing one file's samples) become clips of their own.
    items = [dict(it, subsong=k) for it in items for k in range(it["num_subsongs"] if args.subsongs else 1)]
    if args.limit:
        items = items[:args.limit]
    log(f"{n_modules} unique modules in {len({i['package'] for i in items})} packages, {len(items)} subsongs to do; "
        f"{len(not_modules)} files with a module extension are not modules; skipped packages: {skipped}")

    taken = set()
    for it in items:
        it["name"] = clip_name(it["package"], it["path"], taken, f"_s{it['subsong']}" if it["subsong"] else "")
    versions = {p: package_version(p) for p in {i["package"] for i in items}}

    kept, dropped, results = [], [], []
    with cf.ProcessPoolExecutor(max_workers=args.jobs) as ex:
        futs = {ex.submit(process, it, work, render_bin, args.max_seconds, bias_ms): it for it in items}
        for fut in cf.as_completed(futs):
            it = futs[fut]
            try:
                res = fut.result()
            except Exception as e:  # a bug on one file must not lose the corpus
                res = dict(item=it, drop=f"analysis failed: {type(e).__name__}: {e}")
            results.append(res)
            name = it["name"]
            if "drop" in res:
                dropped.append(res)
                for ext in (".flac", ".beats", ".json"):
                    if os.path.exists(os.path.join(out_dir, name + ext)):
                        os.remove(os.path.join(out_dir, name + ext))
                log(f"drop {name}: {res['drop']}")
                continue
            lic, how = licence_of(it["package"], it["path"])
            lic = LICENCE_NAMES.get(lic, lic)
            res["licence"] = lic
            if UNCLEAR_LICENCE.match(lic):
                res["drop"] = f"licence: {lic}"
                dropped.append(res)
                log(f"drop {name}: {res['drop']}")
                for ext in (".flac", ".beats", ".json"):
                    if os.path.exists(os.path.join(out_dir, name + ext)):
                        os.remove(os.path.join(out_dir, name + ext))
                continue
            write_clip(out_dir, name, res, lic, how, versions[it["package"]])
            kept.append(res)
            c = res["check"]
            log(f"keep {name}: {len(res['beats'])} beats, rpb {res['choice']['rows_per_beat']} "
                f"({res['choice']['rpb_how']}), {res['tempo']['median']:.0f} bpm, lag {c['lag_ms']:+.1f} ms, "
                f"ratio {c['beat_ratio']:.2f}")

    # Remove clips of earlier runs that are not part of this one.
    names = {r["item"]["name"] for r in kept}
    for f in os.listdir(out_dir):
        stem, ext = os.path.splitext(f)
        if ext in (".flac", ".beats", ".json") and stem not in names and stem != "SUMMARY":
            os.remove(os.path.join(out_dir, f))

    kept.sort(key=lambda r: r["item"]["name"])
    dropped.sort(key=lambda r: r["item"]["name"])
    write_atomic(os.path.join(out_dir, "LICENSES.tsv"), "clip\tpackage\tfile\tlicence\n" + "".join(
        f"{r['item']['name']}\t{r['item']['package']}\t{r['item']['path']}\t{r['licence']}\n" for r in kept))
    def drop_row(r):
        c = r.get("check", {})
        music = r["music_end"] - r["music_start"] if "music_end" in r else 0.0
        return (f"{r['item']['name']}\t{r['item']['package']}\t{r['item']['path']}\t{r['drop']}\t{music:.1f}\t"
                f"{c.get('lag_ms', '')}\t{c.get('beat_ratio', '')}\t{c.get('beat_vs_other_rows', '')}\n")
    write_atomic(os.path.join(out_dir, "DROPPED.tsv"),
                 "clip\tpackage\tfile\treason\tmusic_s\tlag_ms\tbeat_ratio\tbeat_vs_other_rows\n"
                 + "".join(drop_row(r) for r in dropped))
    # Every file's analysis (kept or not), for checking the rule and the thresholds later.
    write_atomic(os.path.join(work, "analysis.json"), json.dumps([
        {k: v for k, v in r.items() if k not in ("beats", "positions")} for r in results], indent=0, default=str))

    cpu1 = os.times()
    cpu = (cpu1.user + cpu1.system + cpu1.children_user + cpu1.children_system) - \
          (cpu0.user + cpu0.system + cpu0.children_user + cpu0.children_system)
    summary = metrical_rule.summarise(kept, dropped, results)
    summary.update(
        unique_modules=n_modules, subsongs_rendered=len(items),
        clips=len(kept), hours=round(sum(r["duration"] for r in kept) / 3600, 3),
        music_hours=round(sum(r["music_end"] - r["music_start"] for r in kept) / 3600, 3),
        beats=sum(len(r["beats"]) for r in kept), dropped=len(dropped),
        packages_skipped=skipped, not_modules=[f"{i['package']}:{i['path']} ({i['file']})" for i in not_modules],
        duplicates={r["item"]["name"]: r["item"]["duplicates"] for r in kept if r["item"]["duplicates"]},
        licences=_count(r["licence"] for r in kept), detector_bias_ms=round(bias_ms, 2),
        cpu_s_this_run=round(cpu, 1), wall_s_this_run=round(time.time() - wall0, 1),
        cpu_s_per_clip_sum=round(sum(r.get("cpu_s", 0) for r in results), 1),
        thresholds=dict(min_music_s=MIN_MUSIC_S, max_lag_ms=MAX_LAG_MS, min_beat_ratio=MIN_BEAT_RATIO))
    write_atomic(os.path.join(out_dir, "SUMMARY.json"), json.dumps(summary, indent=1) + "\n")
    write_atomic(complete, time.strftime("%Y-%m-%dT%H:%M:%S%z") + f" {len(kept)} clips\n")
    log(f"done: {len(kept)} clips, {summary['hours']:.2f} h, {len(dropped)} dropped, CPU {cpu:.0f} s")


def _count(values):
    d = {}
    for v in values:
        d[v] = d.get(v, 0) + 1
    return dict(sorted(d.items(), key=lambda kv: -kv[1]))


if __name__ == "__main__":
    main()
