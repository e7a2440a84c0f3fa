#!/usr/bin/env python3
"""docs/reference/osc.md against the program: the OSC and VMC addresses rt/output/osc_output.cpp can send
are exactly the tables' addresses, and a real run of `d2m live --osc --vmc` with two `oscdump` receivers
gets only tabled addresses, with the argument types the table gives, and every address whose rate is
periodic (Hz, every second) within the run.

check_osc_table.py BUILD_DIR SOURCE_DIR"""
import os
import re
import socket
import subprocess
import sys
import tempfile
import time


def table(doc):
    rows = {}
    for line in open(doc, encoding="utf-8"):
        m = re.match(r"\|\s*`(/[^`]+)`\s*\|\s*([^|]*)\|\s*([^|]*)\|", line)
        if m:
            rows[m.group(1)] = (m.group(2).replace(" ", ""), m.group(3).strip())
    return rows


def code_addresses(src):
    text = open(os.path.join(src, "rt", "output", "osc_output.cpp"), encoding="utf-8").read()
    osc = {"/d2m" + a for a in re.findall(r'pre \+ "(/[^"]+)"', text)}
    vmc = set(re.findall(r'add\("(/VMC/[^"]+)"', text))
    return osc | vmc


def free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def received(build, work):
    d2m = os.path.join(build, "d2m")
    song = os.path.join(work, "song.wav")
    subprocess.run([d2m, "demo-song", "-o", song], check=True, capture_output=True)
    ports = [free_udp_port(), free_udp_port()]
    dumps = [subprocess.Popen(["oscdump", "-L", str(p)], stdout=open(os.path.join(work, f"dump{p}"), "w"), stderr=subprocess.DEVNULL)
             for p in ports]
    try:
        time.sleep(0.5)
        # Real time, so that the 100 Hz and 10 Hz streams and the per-second ones run as on a stage.
        subprocess.run([d2m, "live", "--motions", "builtin", "--file", song, "--headless", "--quiet", "--duration", "7",
                        "--osc", f"127.0.0.1:{ports[0]}", "--vmc", f"127.0.0.1:{ports[1]}"], check=True, timeout=120,
                       env=dict(os.environ, HOME=work, XDG_CACHE_HOME=os.path.join(work, "cache")))
        time.sleep(0.5)
    finally:
        for d in dumps:
            d.terminate()
            d.wait()
    seen = {}
    for p in ports:
        for line in open(os.path.join(work, f"dump{p}"), encoding="utf-8", errors="replace"):
            parts = line.split()
            # oscdump: "/address types args..." (bundles: "[...]"-stamped lines of the same form)
            for i, w in enumerate(parts):
                if w.startswith("/"):
                    seen.setdefault(w, set()).add(parts[i + 1] if i + 1 < len(parts) else "")
                    break
    return seen


def main():
    build, src = sys.argv[1], sys.argv[2]
    doc = os.path.join(src, "docs", "reference", "osc.md")
    rows = table(doc)
    problems = []
    code = code_addresses(src)
    if len(code) < 10:
        problems.append(f"found only {len(code)} addresses in rt/output/osc_output.cpp: has the way it names them changed?")
    problems += [f"{a} is sent by the code but not in {doc}" for a in sorted(code - set(rows))]
    problems += [f"{a} is in {doc} but the code never sends it" for a in sorted(set(rows) - code)]
    with tempfile.TemporaryDirectory() as work:
        seen = received(build, work)
    for a, types in sorted(seen.items()):
        if a not in rows:
            problems.append(f"{a} arrived but is not in the table")
        elif types != {rows[a][0]}:
            problems.append(f"{a} arrived with types {sorted(types)}, the table says {rows[a][0]}")
    periodic = [a for a, (_, rate) in rows.items() if re.search(r"Hz|every second", rate)]
    problems += [f"{a} ({rows[a][1]}) never arrived in 7 s" for a in periodic if a not in seen]
    for p in problems:
        print("check_osc_table:", p)
    if problems:
        return 1
    print(f"check_osc_table: {len(rows)} addresses tabled and in the code; {len(seen)} arrived, every periodic one among them")
    return 0


if __name__ == "__main__":
    sys.exit(main())
