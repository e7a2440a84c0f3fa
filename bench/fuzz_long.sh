#!/usr/bin/env bash
# The libFuzzer targets for a long run each (default 10 minutes), with the production limits: the BVH reader,
# the .d2mdb loader, the manifest and the audio reader (libsndfile, then FFmpeg). CI runs them briefly (scripts/test.sh); this is the long run.
# Usage: bench/fuzz_long.sh [SECONDS] [BUILD_DIR]   (needs clang; builds build/fuzz; seeds from BUILD_DIR/d2m)
# A run longer than 30 s on one input is reported as a hang: libsndfile has hung on crafted WAV headers twice.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
d2m="${2:-build/release}/d2m"
CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DD2M_FUZZ=ON -DD2M_BENCH=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined" >/dev/null
cmake --build build/fuzz --target fuzz_bvh_reader fuzz_motion_db fuzz_manifest fuzz_audio_reader -j "$(nproc)" >/dev/null
mkdir -p build/fuzz/long/{bvh,d2mdb,manifest,audio}
"$d2m" builtin-library -o build/fuzz/long/seed >/dev/null
for f in build/fuzz/long/seed/*.bvh; do head -c 6000 "$f" > "build/fuzz/long/bvh/$(basename "$f")"; done
clip=$(ls build/fuzz/long/seed/*.bvh | head -1)
awk 'n && NR > n + 90 {exit} /^Frames:/ {print "Frames: 90"; next} {print} /^Frame Time:/ {n = NR}' "$clip" > build/fuzz/long/tiny.bvh
"$d2m" motion-db build build/fuzz/long/tiny.bvh -o build/fuzz/long/tiny.d2mdb >/dev/null
tail -c +33 build/fuzz/long/tiny.d2mdb > build/fuzz/long/d2mdb/tiny
cp data/motions/cmu-salsa/d2m-manifest.json build/fuzz/long/manifest/
"$d2m" demo-song -o build/fuzz/long/song.wav >/dev/null
for ext in wav flac ogg mp3 m4a; do
  ffmpeg -loglevel error -y -t 0.25 -i build/fuzz/long/song.wav -ar 8000 "build/fuzz/long/audio/seed.$ext"
done
for t in bvh_reader:bvh:8192 motion_db:d2mdb:65536 manifest:manifest:4096 audio_reader:audio:16384; do
  IFS=: read -r target corpus len <<< "$t"
  echo "== $target, $seconds s"
  LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp build/fuzz/tests/fuzz_$target -max_total_time="$seconds" -max_len="$len" -rss_limit_mb=2048 -timeout=30 "build/fuzz/long/$corpus" 2>&1 | grep -E "^Done|ERROR|SUMMARY|Test unit written|Slowest unit" || true
done
