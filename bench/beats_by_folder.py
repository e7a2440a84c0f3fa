#!/usr/bin/python3
"""Runs `d2m beats --bars` (offline, and with --online the live tracker) on every clip of
../shared/data/audio, two at a time, and scores each folder with bench/score_dir.py's measures, real
recordings (gtzan) first.
Usage: beats_by_folder.py D2M OUT_DIR [--online] [--jobs N] [--folders a,b] [--per-clip] [-- extra d2m beats options]"""
import concurrent.futures
import glob
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import score_dir  # noqa: E402

FOLDERS = ["gtzan", "fof", "rendered", "lmms", "hydrogen"]


def main():
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    argv = argv[:argv.index("--")] if "--" in argv else argv
    d2m, out = argv[0], argv[1]
    online = "--online" in argv
    jobs = int(argv[argv.index("--jobs") + 1]) if "--jobs" in argv else 2
    data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data", "audio")
    os.makedirs(out, exist_ok=True)
    folders = argv[argv.index("--folders") + 1].split(",") if "--folders" in argv else FOLDERS
    clips = sorted(f for folder in folders for f in glob.glob(os.path.join(data, folder, "*.flac")))

    def run(f):
        name = os.path.basename(f)[:-5]
        cmd = [d2m, "beats", "--bars", f] + (["--online"] if online else []) + extra
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"{name}: {r.stderr}")
        open(os.path.join(out, name + ".beats"), "w").write(r.stdout)
        for line in r.stderr.splitlines():
            if "level changes" in line:
                open(os.path.join(out, name + ".levels"), "w").write(line.split(" level changes")[0].split()[-1])
    with concurrent.futures.ThreadPoolExecutor(jobs) as ex:
        list(ex.map(run, clips))
    for folder in folders:
        r = subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "score_dir.py"),
                            data, out, "--folder", folder] + (["--per-clip"] if "--per-clip" in argv else []),
                           capture_output=True, text=True)
        print(f"{folder:9s} {r.stdout.strip().splitlines()[-1] if r.stdout.strip() else r.stderr}")


if __name__ == "__main__":
    main()
