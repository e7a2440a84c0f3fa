#!/usr/bin/env python3
"""Every shell command in the code blocks of README.md and docs/ is run, or marked as needing what the test
machine lacks, so that the documents' commands keep working as the program changes.

A line of a ```sh block is a command (backslash continuations joined). A line ending in `# needs: TAG[, TAG]`
is not run; its tags must be among NEEDS. The other lines run, block by block in the order of their file, in
one scratch folder per file that starts with `song.wav` (the demo song), with the build's d2m first on the
PATH, under xvfb-run when there is no display. A block runs as one `bash -euo pipefail` script; the port
8080 is replaced by a free one, and after a line ending in `&` (a server started in the background) the
script waits for that port before going on and stops the server at the end of the block.

check_code_blocks.py BUILD_DIR SOURCE_DIR"""
import concurrent.futures
import glob
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile

NEEDS = {
    "jack": "a JACK server with real audio hardware",
    "sound-card": "an audio interface",
    "loopback": "a cable from an output of the interface to an input",
    "display": "a screen and speakers to watch and hear",
    "browser": "a person with a web browser",
    "receiver": "a VJ tool, an avatar app or a Link peer on the network",
    "root": "installing packages on the machine",
    "build": "a full build, which the test suite itself is",
    "shared-data": "../shared/data",
}


def blocks(path):
    """[(first line number, [(line number, command, needs or None)])] of the file's shell blocks."""
    out, cur, start, lang = [], None, 0, None
    lines = open(path, encoding="utf-8").read().split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        fence = re.match(r"^\s*```(\S*)", line)
        if fence and cur is None:
            lang, cur, start = fence.group(1), [], i + 1
        elif fence:
            if lang in ("sh", "bash", "shell"):
                out.append((start, cur))
            cur = None
        elif cur is not None and lang in ("sh", "bash", "shell"):
            n, text = i + 1, line
            while text.endswith("\\") and i + 1 < len(lines):
                i += 1
                text = text[:-1] + " " + lines[i].strip()
            stripped = text.strip()
            if stripped and not stripped.startswith("#"):
                m = re.search(r"#\s*needs:\s*(.+)$", stripped)
                needs = [t.strip() for t in m.group(1).split(",")] if m else None
                cur.append((n, stripped, needs))
        i += 1
    return out


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def script(commands, port):
    body = ["set -euo pipefail", "trap 'kill $(jobs -p) 2>/dev/null || true; wait 2>/dev/null || true' EXIT"]
    for cmd in commands:
        cmd = cmd.replace("8080", str(port))
        body.append(cmd)
        if cmd.rstrip().endswith("&"):
            body.append(f"for i in $(seq 300); do curl -s -o /dev/null localhost:{port}/ && break; sleep 0.1; done")
    return "\n".join(body) + "\n"


def run_file(path, src, build, tmp, env, wrap):
    """Runs one file's blocks in order in its own folder: (problems, (commands run, commands marked))."""
    problems, ran, marked = [], 0, 0
    rel = os.path.relpath(path, src)
    work = os.path.join(tmp, rel.replace("/", "_"))
    os.makedirs(os.path.join(work, "home"))
    subprocess.run([os.path.join(build, "d2m"), "demo-song", "-o", os.path.join(work, "song.wav")], check=True, capture_output=True, env=env)
    fenv = dict(env, HOME=os.path.join(work, "home"))
    for start, lines in blocks(path):
        for n, cmd, needs in lines:
            if needs is not None:
                marked += 1
                problems += [f"{rel}:{n}: unknown need '{t}' (known: {', '.join(sorted(NEEDS))})" for t in needs if t not in NEEDS]
        runnable = [cmd for _, cmd, needs in lines if needs is None]
        if not runnable:
            continue
        text = script(runnable, free_port())
        try:
            r = subprocess.run(wrap + ["bash", "-c", text], cwd=work, env=fenv, capture_output=True, text=True, timeout=240)
            failed, output = r.returncode != 0, (r.stdout + r.stderr)[-3000:]
        except subprocess.TimeoutExpired:
            failed, output = True, "timed out after 240 s"
        ran += len(runnable)
        if failed:
            problems.append(f"{rel}:{start}: the block failed:\n{text}--- its output:\n{output}")
    return problems, (ran, marked)


def main():
    # One X server for all the blocks (two xvfb-run -a side by side can pick the same display).
    if not os.environ.get("DISPLAY") and shutil.which("xvfb-run") and not os.environ.get("D2M_DOCS_UNDER_XVFB"):
        os.environ["D2M_DOCS_UNDER_XVFB"] = "1"
        os.execvp("xvfb-run", ["xvfb-run", "-a", sys.executable, os.path.abspath(__file__)] + sys.argv[1:])
    build, src = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    files = [os.path.join(src, "README.md")] + sorted(glob.glob(os.path.join(src, "docs", "**", "*.md"), recursive=True))
    problems, counts = [], []
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, PATH=build + os.pathsep + os.environ["PATH"], XDG_CACHE_HOME=os.path.join(tmp, "cache"))
        # The default library's database, built once for all the files (they run side by side).
        subprocess.run([os.path.join(build, "d2m"), "motion-db", "info", "default"], check=True, capture_output=True, env=env)
        wrap = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            for p, c in pool.map(lambda path: run_file(path, src, build, tmp, env, wrap), files):
                problems += p
                counts.append(c)
    ran, marked = sum(c[0] for c in counts), sum(c[1] for c in counts)
    # The README is the guide's door, not the manual (issue 37): everything else belongs in docs/.
    readme_lines = len(open(files[0], encoding="utf-8").read().splitlines())
    if readme_lines > 200:
        problems.append(f"README.md has {readme_lines} lines: move the detail into docs/ (at most 200)")
    for p in problems:
        print("check_code_blocks:", p)
    if problems:
        return 1
    print(f"check_code_blocks: {ran} commands ran, {marked} are marked as needing what this machine lacks, in {len(files)} files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
