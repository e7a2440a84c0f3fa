#!/usr/bin/env python3
"""The JSON schemas of docs/reference/schemas against what the program writes: `d2m analyze --json` (a song
and a silent file), every line of `d2m live --events`, and the web API's answers while a real job runs
through `d2m serve`. Each schema also has to refuse a document with a field it does not describe, so that a
schema too loose to fail is caught.

check_schemas.py BUILD_DIR SOURCE_DIR"""
import copy
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request
import uuid
import wave

import jsonschema

problems = []


def validator(src, name):
    schema = json.load(open(os.path.join(src, "docs", "reference", "schemas", f"{name}.schema.json"), encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def check(v, doc, what):
    errors = sorted(v.iter_errors(doc), key=lambda e: list(e.path))
    for e in errors[:5]:
        problems.append(f"{what}: {'/'.join(map(str, e.path))}: {e.message}")
    # The same document with a field the schema does not describe must be refused.
    if not errors and isinstance(doc, dict):
        extra = copy.deepcopy(doc)
        extra["undocumented_field"] = 1
        if v.is_valid(extra):
            problems.append(f"{what}: the schema accepts a field it does not describe")
    return not errors


def run(*args, **kw):
    return subprocess.run(list(args), check=True, capture_output=True, text=True, timeout=300, **kw)


def main():
    build, src = sys.argv[1], sys.argv[2]
    d2m = os.path.join(build, "d2m")
    with tempfile.TemporaryDirectory() as work:
        env = dict(os.environ, HOME=work, XDG_CACHE_HOME=os.path.join(work, "cache"))
        song = os.path.join(work, "song.wav")
        run(d2m, "demo-song", "-o", song, env=env)

        analysis = validator(src, "analysis")
        run(d2m, "analyze", song, "--json", os.path.join(work, "a.json"), env=env)
        check(analysis, json.load(open(os.path.join(work, "a.json"))), "d2m analyze --json (demo song)")
        silent = os.path.join(work, "silent.wav")
        with wave.open(silent, "wb") as w:
            w.setnchannels(1), w.setsampwidth(2), w.setframerate(44100), w.writeframes(b"\0\0" * 44100 * 3)
        run(d2m, "analyze", silent, "--json", os.path.join(work, "s.json"), env=env)
        s = json.load(open(os.path.join(work, "s.json")))
        check(analysis, s, "d2m analyze --json (silence)")
        if not s.get("silent") or "note" not in s:
            problems.append("d2m analyze of silence does not say it is silent")

        events = validator(src, "live-events")
        log = os.path.join(work, "e.jsonl")
        run(d2m, "live", "--motions", "builtin", "--file", song, "--freewheel", "--headless", "--quiet", "--events", log, env=env)
        kinds = {}
        for n, line in enumerate(open(log, encoding="utf-8"), 1):
            e = json.loads(line)
            kinds[e.get("type")] = kinds.get(e.get("type"), 0) + 1
            if not check(events, e, f"d2m live --events line {n}"):
                break
        for k in ["beat", "downbeat", "tempo", "intensity", "keyframe"]:
            if k not in kinds:
                problems.append(f"d2m live --events wrote no {k} line on the demo song")

        job, created = validator(src, "job"), validator(src, "job-created")
        server = subprocess.Popen([d2m, "serve", "--port", "0", "--data", os.path.join(work, "serve"), "--workers", "1"],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        try:
            line = server.stdout.readline()  # "d2m serve: listening on http://127.0.0.1:PORT (data in ...)"
            base = line.split("listening on ")[1].split()[0].rstrip("/")
            boundary = uuid.uuid4().hex
            body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"audio\"; filename=\"song.wav\"\r\n"
                    f"Content-Type: audio/wav\r\n\r\n").encode() + open(song, "rb").read() + (
                    f"\r\n--{boundary}\r\nContent-Disposition: form-data; name=\"motions\"\r\n\r\nbuiltin"
                    f"\r\n--{boundary}--\r\n").encode()
            req = urllib.request.Request(base + "/api/jobs", data=body, headers={"Content-Type": f"multipart/form-data; boundary={boundary}"})
            with urllib.request.urlopen(req, timeout=60) as r:
                answer = json.load(r)
                if r.status != 202:
                    problems.append(f"POST /api/jobs answered {r.status}")
            check(created, answer, "POST /api/jobs")
            states, deadline = set(), time.time() + 180
            while time.time() < deadline:
                with urllib.request.urlopen(base + answer["status_url"], timeout=30) as r:
                    j = json.load(r)
                states.add(j["state"])
                check(job, j, f"GET /api/jobs/ID ({j['state']})")
                if j["state"] in ("done", "failed"):
                    break
                time.sleep(0.2)
            if j["state"] != "done":
                problems.append(f"the web job ended {j['state']}: {j.get('error')}")
        finally:
            server.terminate()
            server.wait(timeout=30)
    for p in problems:
        print("check_schemas:", p)
    if problems:
        return 1
    print(f"check_schemas: analysis (song, silence), {sum(kinds.values())} event lines ({', '.join(sorted(kinds))}), "
          f"the web job ({', '.join(sorted(states))}) all match their schemas")
    return 0


if __name__ == "__main__":
    sys.exit(main())
