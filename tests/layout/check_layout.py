#!/usr/bin/env python3
"""The source tree keeps its layout: offline/ is grouped by part (no source file stands directly in it, its
CMakeLists.txt aside), rt/ includes nothing of offline/, viewer/ or cli/ (the runtime library stands alone),
viewer/ nothing of offline/ or cli/ (it only consumes poses), and offline/ nothing of viewer/ or cli/ (the
command line sits on top of both).

check_layout.py SOURCE_DIR; with --self-test it also plants one break of each rule in a scratch tree and
requires the check to report it (so that a check that cannot fail is caught)."""
import os
import re
import shutil
import sys
import tempfile

SOURCE_SUFFIXES = (".cpp", ".hpp", ".h", ".cc", ".cxx", ".inc")
# folder -> the top-level folders its #include lines must not reach into
FORBIDDEN = {"rt": ["offline", "viewer", "cli"], "viewer": ["offline", "cli"], "offline": ["viewer", "cli"]}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')


def sources(folder):
    for root, _, names in os.walk(folder):
        for name in sorted(names):
            if name.endswith(SOURCE_SUFFIXES):
                yield os.path.join(root, name)


def problems(src):
    found = []
    offline = os.path.join(src, "offline")
    for name in sorted(os.listdir(offline)):
        if os.path.isfile(os.path.join(offline, name)) and name.endswith(SOURCE_SUFFIXES):
            found.append(f"offline/{name} stands directly in offline/: it belongs in one of its parts")
    for folder, banned in FORBIDDEN.items():
        for path in sources(os.path.join(src, folder)):
            with open(path, encoding="utf-8", errors="replace") as f:
                for number, line in enumerate(f, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    # A relative include is judged by where it lands, a rooted one by its first folder.
                    here = os.path.normpath(os.path.join(os.path.dirname(path), m.group(1)))
                    target = here if os.path.exists(here) else os.path.join(src, m.group(1))
                    top = os.path.relpath(os.path.normpath(target), src).split(os.sep)[0]
                    if top in banned:
                        found.append(f"{os.path.relpath(path, src)}:{number}: {folder}/ includes {top}/ ({m.group(1)})")
    return found


def self_test():
    # Each planted break alone, in a scratch tree that otherwise keeps every rule, must be reported.
    breaks = {
        "offline/stray.cpp": "int x;\n",
        "rt/core/bad.hpp": '#include "offline/music/music_analysis.hpp"\n',
        "rt/dsp/bad.cpp": '#include "../../offline/motion/manifest.hpp"\n',
        "viewer/bad.cpp": '#include <offline/formats/bvh_reader.hpp>\n',
        "offline/serve/bad.cpp": '#include "cli/commands.hpp"\n',
    }
    for planted, text in breaks.items():
        scratch = tempfile.mkdtemp(prefix="d2m-layout-")
        try:
            for folder in ["rt/core", "rt/dsp", "viewer", "cli", "offline/music", "offline/motion", "offline/formats", "offline/serve"]:
                os.makedirs(os.path.join(scratch, folder), exist_ok=True)
            for good in ["offline/music/music_analysis.hpp", "offline/motion/manifest.hpp", "offline/formats/bvh_reader.hpp", "cli/commands.hpp"]:
                open(os.path.join(scratch, good), "w").close()
            open(os.path.join(scratch, "offline/CMakeLists.txt"), "w").close()
            with open(os.path.join(scratch, "offline/music/ok.cpp"), "w") as f:
                f.write('#include "music_analysis.hpp"\n#include "rt/core/error.hpp"\n')
            if problems(scratch):
                print(f"check_layout: self-test: a scratch tree that keeps every rule is reported: {problems(scratch)}")
                return False
            with open(os.path.join(scratch, planted), "w") as f:
                f.write(text)
            if not problems(scratch):
                print(f"check_layout: self-test: {planted} ({text.strip()}) is not reported")
                return False
        finally:
            shutil.rmtree(scratch)
    print(f"check_layout: self-test: each of {len(breaks)} planted breaks is reported")
    return True


def main():
    args = [a for a in sys.argv[1:] if a != "--self-test"]
    src = args[0] if args else os.path.join(os.path.dirname(__file__), "..", "..")
    found = problems(src)
    for p in found:
        print("check_layout:", p)
    if found:
        return 1
    print("check_layout: offline/ is grouped by part; rt/, viewer/ and offline/ include only what they may")
    if "--self-test" in sys.argv and not self_test():
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
