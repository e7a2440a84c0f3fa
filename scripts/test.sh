#!/usr/bin/env bash
# The whole test suite: install, build with -Werror, run every test; bounded libFuzzer runs of the
# readers; the concurrency tests under ThreadSanitizer; then the tests again under ASan+UBSan (last, so ctest's summary closes the output). Tests that need ../shared/data fail instead of skipping
# when D2M_REQUIRE_DATA=1.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc)
# As root (CI's throwaway machine), the install test also installs the Debian package, runs it and removes it.
if [ "$(id -u)" -eq 0 ]; then export D2M_TEST_DEB_INSTALL=${D2M_TEST_DEB_INSTALL:-1}; fi
start=$SECONDS
stage() { echo "== $1 (at $((SECONDS - start)) s)"; }

stage "release build and tests"
scripts/build.sh build/test -DCMAKE_BUILD_TYPE=Release -DD2M_WERROR=ON
ctest --test-dir build/test --output-on-failure -j "$jobs"

stage "libFuzzer: BVH reader, motion database loader, manifest, audio reader"
CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DD2M_FUZZ=ON -DD2M_BENCH=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined" >/dev/null
cmake --build build/fuzz --target fuzz_bvh_reader fuzz_motion_db fuzz_manifest fuzz_audio_reader -j "$jobs"
corpus=build/fuzz/corpus
mkdir -p "$corpus"
build/test/d2m builtin-library -o build/fuzz/seed >/dev/null
for f in build/fuzz/seed/*.bvh; do head -c 6000 "$f" > "$corpus/$(basename "$f")"; done
build/fuzz/tests/fuzz_bvh_reader -runs=30000 -max_len=8192 -rss_limit_mb=1024 "$corpus" 2>&1 | tail -3
# The loader's seed: a real database of one short clip, its payload without the header.
dbcorpus=build/fuzz/corpus-d2mdb
mkdir -p "$dbcorpus"
clip=$(ls build/fuzz/seed/*.bvh | head -1)
awk 'n && NR > n + 90 {exit} /^Frames:/ {print "Frames: 90"; next} {print} /^Frame Time:/ {n = NR}' "$clip" > build/fuzz/tiny.bvh
build/test/d2m motion-db build build/fuzz/tiny.bvh -o build/fuzz/tiny.d2mdb >/dev/null
tail -c +33 build/fuzz/tiny.d2mdb > "$dbcorpus/tiny"
mcorpus=build/fuzz/corpus-manifest
mkdir -p "$mcorpus"
cp data/motions/cmu-salsa/d2m-manifest.json "$mcorpus/"
build/fuzz/tests/fuzz_manifest -runs=20000 -max_len=4096 -rss_limit_mb=1024 "$mcorpus" 2>&1 | tail -1
build/fuzz/tests/fuzz_motion_db -runs=20000 -max_len=$(($(stat -c %s "$dbcorpus/tiny") + 1024)) -rss_limit_mb=1024 "$dbcorpus" 2>&1 | tail -3
# The audio reader's seeds: a quarter second of the demo song in each format people bring.
acorpus=build/fuzz/corpus-audio
mkdir -p "$acorpus"
build/test/d2m demo-song -o build/fuzz/song.wav >/dev/null
for ext in wav flac ogg mp3 m4a; do ffmpeg -loglevel error -y -t 0.25 -i build/fuzz/song.wav -ar 8000 "$acorpus/seed.$ext"; done
LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp build/fuzz/tests/fuzz_audio_reader -runs=3000 -max_len=16384 -rss_limit_mb=1024 "$acorpus" 2>&1 | tail -3

stage "ThreadSanitizer: the engine's threads, the pose bus, the disk writer, the outputs, the beat sources (Link, MIDI clock, OSC in), JACK's reconnect, the analysis's decoder thread"
# -O1 without debug information keeps this build short; ThreadSanitizer's reports still name the functions.
cmake -S . -B build/tsan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DD2M_WERROR=ON -DD2M_TSAN=ON -DD2M_BENCH=OFF >/dev/null
cmake --build build/tsan --target d2m d2m_unit_tests d2m_service_tests -j "$jobs"
# A report makes the process exit 66 at once, so a race in a d2m that a service test starts fails that test.
concurrency='^(LiveEngine\..*|PoseBus\..*|DiskWriter\..*|Jack\.BeatEventsArriveWithTheRightJackFrames|Jack\.ServerStopsMidRunAndComesBack|Osc\.BeatsTempoAndVmcBonesArriveWithTheRightTypesAndRates|BeatSources\..*|Analyze\.JsonHasEveryFieldAndSilenceIsSaid|Cli\.M4aGivesTheBeatsOfItsWavAndACutOneIsRefused)$'
TSAN_OPTIONS="halt_on_error=1 exitcode=66" ctest --test-dir build/tsan --output-on-failure -j "$jobs" -R "$concurrency"

stage "AddressSanitizer + UndefinedBehaviorSanitizer build and tests"
# -O1, as AddressSanitizer's documentation advises for speed; a Debug build, so the assertions stay on.
# No debug information (reports still name the functions, from the symbol table) and batches of 16
# files: this build is CI's longest (638 s with -g and batches of 8, 463 s without -g; 315 s so on a
# quiet machine), and CI has 30 minutes.
scripts/build.sh build/asan -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1" -DD2M_WERROR=ON -DD2M_SANITIZE=ON -DD2M_BENCH=OFF \
  -DCMAKE_UNITY_BUILD_BATCH_SIZE=16
# Left out here, run above in the release build: the beat sources' timing floors against real peers (under
# ThreadSanitizer above), the tests that judge real-time timing over a minute
# or more of music (their code paths are also in shorter tests below), the browser test (the server it
# drives is in the Serve tests below), and tests that mostly wait: on a server's time limit, a full
# queue or a crash loop, on a JACK server stopped and restarted (also under ThreadSanitizer above), and
# the callback's allocation count at the two longer periods (the 64-frame one stays). Under the
# sanitizers the first six took about four of CI's 30 minutes, the others 110 s of test time.
realtime='^(BeatSources\..*|Jack\.LongPeriodsAndABufferSizeChangeKeepTheBeatsOnTheClicks|Jack\.LatencyAgreesWithJackIodelayAndWithTheEngineOnTheSameClicks|Jack\.LatencyThroughAPortAudioDevice|Jack\.LinkPeersFollowTheTempoAndBeatsD2mHears|Osc\.VjPhaseRisesWrapsOnTheBeatAndTheLeadShiftsIt|WebApp\..*|Serve\.AJobThatTakesTheServerDownTwiceFailsInsteadOfLooping|Serve\.AFullQueueSays429WithRetryAfter|Serve\.AJobOverItsTimeLimitIsStoppedAndAKilledServerLeavesNoJobBehind|Jack\.ServerStopsMidRunAndComesBack|Periods/EngineCallback\.AllocatesNothing/(128|256))$'
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build/asan --output-on-failure -j "$jobs" -E "$realtime"
echo "== done in $((SECONDS - start)) s"
