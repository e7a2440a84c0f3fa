#!/usr/bin/env python3
"""Every library the built executables and module load (ldd) is named in THIRD_PARTY.md, by its Debian
source package in the first column of one of its tables.

check_third_party.py BUILD_DIR [THIRD_PARTY.md]; with --self-test it also drops each named row in turn from
a copy of the file and requires the check to fail then (so that a check that cannot fail is caught)."""
import os
import re
import subprocess
import sys

BINARIES = ["d2m", "d2m-stage", "d2m_ffmpeg.so"]


def loaded_libraries(build):
    libs = {}
    for name in BINARIES:
        path = os.path.join(build, name)
        if not os.path.isfile(path):
            sys.exit(f"check_third_party: {path} is not built")
        out = subprocess.run(["ldd", path], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            line = line.strip()
            if "not found" in line:
                sys.exit(f"check_third_party: {name}: {line}")
            m = re.match(r"(\S+) => (/\S+)", line) or re.match(r"(/\S+) \(", line)
            if m:
                libs.setdefault(m.group(m.lastindex), set()).add(name)
    return libs


def spellings(lib):
    # Debian 12 merges /lib into /usr/lib: the package lists one spelling of the path, ldd may print the other.
    out = {lib, os.path.realpath(lib)}
    for p in list(out):
        out.add(p[4:] if p.startswith("/usr/lib/") else "/usr" + p if p.startswith("/lib") else p)
    return out


def source_packages(libs):
    """{library: Debian source package or None}, with one dpkg-query for all of them."""
    paths = sorted(set().union(*(spellings(lib) for lib in libs)))
    r = subprocess.run(["dpkg-query", "-S"] + paths, capture_output=True, text=True)
    owner = {}
    for line in r.stdout.splitlines():
        pkgs, _, path = line.partition(": ")
        owner[path.strip()] = pkgs.split(",")[0].split(":")[0].strip()
    pkgs = sorted(set(owner.values()))
    r = subprocess.run(["dpkg-query", "-W", "-f=${Package} ${source:Package}\n"] + pkgs, capture_output=True, text=True, check=True)
    source = dict(line.split() for line in r.stdout.splitlines())
    out = {}
    for lib in libs:
        pkg = next((owner[p] for p in sorted(spellings(lib)) if p in owner), None)
        out[lib] = source.get(pkg, pkg) if pkg else None
    return out


def named_sources(text):
    names = set()
    for line in text.splitlines():
        m = re.match(r"\|\s*`([^`]+)`\s*\|", line)
        if m:
            names.add(m.group(1))
    return names


def missing(libs, sources, text):
    names = named_sources(text)
    out = []
    for lib, users in sorted(libs.items()):
        src = sources[lib]
        if src is None:
            out.append(f"{lib} (loaded by {', '.join(sorted(users))}) belongs to no Debian package")
        elif src not in names:
            out.append(f"{lib} (loaded by {', '.join(sorted(users))}): Debian source `{src}` is not in THIRD_PARTY.md")
    return out


def main():
    args = [a for a in sys.argv[1:] if a != "--self-test"]
    build = args[0]
    doc = args[1] if len(args) > 1 else os.path.join(os.path.dirname(__file__), "..", "..", "THIRD_PARTY.md")
    text = open(doc, encoding="utf-8").read()
    libs = loaded_libraries(build)
    sources = source_packages(libs)
    problems = missing(libs, sources, text)
    for p in problems:
        print("check_third_party:", p)
    if problems:
        return 1
    print(f"check_third_party: all {len(libs)} libraries of {', '.join(BINARIES)} are in THIRD_PARTY.md")
    if "--self-test" in sys.argv:
        # Leaving out a row that ldd needs must fail the check: three of them, a direct one and two loaded in turn.
        for src in ["ffmpeg", "libsndfile", "x264"]:
            cut = "\n".join(l for l in text.splitlines() if not l.startswith(f"| `{src}` |"))
            if not missing(libs, sources, cut):
                print(f"check_third_party: self-test: without the `{src}` row the check still passes")
                return 1
        print("check_third_party: self-test: a left-out row is caught")
    return 0


if __name__ == "__main__":
    sys.exit(main())
