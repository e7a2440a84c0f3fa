#!/usr/bin/env bash
# Hostile files against d2m: each is crafted here, handed to the command that reads it, and reported with
# its exit code, its message, the time and the peak memory (GNU time). The table in docs/reference/formats.md comes from this.
# Usage: bench/crafted_files.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
d2m="$(cd "${1:-build/release}" && pwd)/d2m"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
hdr='HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
MOTION'
printf '%s\nFrames: 44444444\nFrame Time: 0.016667\n0 0 0 0 0 0 0 0 0\n' "$hdr" > huge_frames.bvh
printf '%s\nFrames: 2\nFrame Time: 1e-11\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n' "$hdr" > tiny_frame_time.bvh
/usr/bin/python3 - <<'PY'
# Deep nesting: 100000 joints each inside the last, well closed. A million joints side by side.
n = 100000
with open('deep_nesting.bvh', 'w') as f:
    f.write('HIERARCHY\nROOT J0\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n')
    for i in range(1, n):
        f.write(f'JOINT J{i}\n{{\n OFFSET 0 1 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n')
    f.write('End Site\n{\n OFFSET 0 1 0\n}\n' + '}\n' * n + 'MOTION\nFrames: 1\nFrame Time: 0.01\n' + '0 ' * (3 * n) + '\n')
with open('million_joints.bvh', 'w') as f:
    f.write('HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n')
    for i in range(1000000):
        f.write(f'JOINT J{i}\n{{\n OFFSET 0 1 0\n CHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{{\n OFFSET 0 1 0\n}}\n}}\n')
    f.write('}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0\n')
PY
# A real database of one short clip, then: its header claiming 2 GB; bytes after its transition table with
# a valid checksum (only the structural checks can catch it).
printf '%s\nFrames: 3\nFrame Time: 0.016667\n0 90 0 0 0 0 0 0 0\n0 90 0 1 0 0 0 0 0\n0 90 0 2 0 0 0 0 0\n' "$hdr" > tiny.bvh
"$d2m" motion-db build tiny.bvh -o tiny.d2mdb > /dev/null
/usr/bin/python3 - <<'PY'
import struct, zlib
b = bytearray(open('tiny.d2mdb', 'rb').read())
claim = bytearray(b[:4096]); claim[16:24] = struct.pack('<Q', 2 << 30)
open('claims_2gb.d2mdb', 'wb').write(claim)
payload = bytes(b[32:]) + b'extra'
b = b[:32] + payload; b[16:24] = struct.pack('<Q', len(payload)); b[24:28] = struct.pack('<I', zlib.crc32(payload))
open('structurally_bad.d2mdb', 'wb').write(b)
PY
# A manifest that excludes every clip, then a later rule for the same clips that sets only fps.
mkdir -p conflict
cp tiny.bvh conflict/a.bvh
printf '{"clips": {"*": {"exclude": true}, "a*": {"fps": 60}}}\n' > conflict/d2m-manifest.json
# A clip whose name holds a quote and a newline (one of the built-in dancer's), danced live with an event log.
"$d2m" builtin-library -o builtin > /dev/null
mkdir -p names
cp "$(ls builtin/*.bvh | head -1)" "names/say \"hi\"
there.bvh"
"$d2m" demo-song -o song.wav > /dev/null
# 82 bytes of WAV whose LIST chunk claims 4 GB (found by the audio reader's fuzzer).
printf 'RIFF\xe6\x0f\0\0WAVEfmt \x10\0\0\0\x01\0\x01\0\x40\x1f\x49\x46\x80\x3e\0\0\x02\0\x10\0LIST\x1a\0\0\xffINFOISFT\x0e\0\0\0Lavf59.27.100\0datassssD4\x04\0' > claims_4gb_chunk.wav
# 83 bytes of WAV whose 26-byte LIST chunk holds an INFO entry claiming 4 GB (the fuzzer: sf_open hung on it).
printf 'RIFF\xe6\x0f\x00\x00WAVEfmt \x10\x00\x00\x00\x01\x00\x01\x00data : \x02\x00\x00\x10\x00LIST\x1a\x00\x00\x00INFOIjFT\xf8\xff\xff\xff\x0e\x00\x00\x00Lavf20.27.100\x00data\x00\x00\x10\x00\x8e' > list_entry_4gb.wav

run() {  # name, then the command
  local name=$1; shift
  local t0 rc
  t0=$(date +%s.%N)
  set +e
  /usr/bin/time -f "%M" -o rss.txt "$@" > out.txt 2>&1
  rc=$?
  set -e
  local dt
  dt=$(echo "$(date +%s.%N) - $t0" | bc)
  printf "| %s | %d | %s | %.2f s | %d MB |\n" "$name" "$rc" "$(grep -v '^$' out.txt | tail -1 | cut -c1-150 | sed 's/|/\\|/g')" "$dt" $(($(tail -1 rss.txt) / 1024))
}
echo "| file | exit | message | time | peak RSS |"
echo "|---|---|---|---|---|"
run "Frames: 44444444 in 300 bytes" "$d2m" motion-db build huge_frames.bvh -o x.d2mdb
run "Frame Time: 1e-11" "$d2m" motion-db build tiny_frame_time.bvh -o x.d2mdb
run "100000 joints nested" "$d2m" motion-db build deep_nesting.bvh -o x.d2mdb
run "1000000 joints side by side" "$d2m" motion-db build million_joints.bvh -o x.d2mdb
run ".d2mdb header claiming 2 GB" "$d2m" motion-db info claims_2gb.d2mdb
run ".d2mdb with trailing bytes, valid CRC" "$d2m" motion-db info structurally_bad.d2mdb
run "manifest: exclude all, then fps for a*" "$d2m" motion-db build conflict -o x.d2mdb
run "WAV, 82 bytes, LIST chunk claiming 4 GB" "$d2m" beats claims_4gb_chunk.wav
run "WAV, 83 bytes, LIST entry claiming 4 GB" "$d2m" beats list_entry_4gb.wav
run "clip named with a quote and a newline" "$d2m" live --file song.wav --freewheel --headless -q --motions names --events ev.jsonl
/usr/bin/python3 -c "import json; [json.loads(l) for l in open('ev.jsonl')]; print('events log: every line parses as JSON')"
ls x.d2mdb 2>/dev/null && echo "note: x.d2mdb was written by one of the cases above" || true
