#!/usr/bin/env bash
# Installs the Debian 12 packages d2m needs, non-interactively: with --runtime only what building and
# running it needs (the quick start), otherwise also everything the tests and benches use.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# What building and running d2m needs (the quick start installs only these).
RUNTIME=(
  cmake ninja-build g++ pkg-config
  # libraries named by the design, and the well-kept ones we use instead of writing our own
  libeigen3-dev libkissfft-dev libboost-dev portaudio19-dev libasound2-dev libjack-jackd2-dev libglfw3-dev libgl-dev
  libsndfile1-dev libsamplerate0-dev libcli11-dev nlohmann-json3-dev libstb-dev zlib1g-dev liblo-dev
  # AAC / M4A and other audio libsndfile does not read
  libavformat-dev libavcodec-dev libavutil-dev libswresample-dev
  # the web application: its HTTP server, and three.js for its page (served from disk, no CDN)
  libcpp-httplib-dev libjs-three
  # glTF 2.0 / VRM characters for the viewer
  libtinygltf-dev
  # Ableton Link, for `d2m live --link` (header-only, with standalone asio)
  ableton-link-dev
  # a screen for the demo's screenshot on a machine without one
  xvfb xauth libgl1-mesa-dri
)
# What the tests and benches need on top.
TESTING=(
  clang libclang-rt-14-dev libgtest-dev libgmock-dev libbenchmark-dev
  # real services and peers the tests and benches start: JACK with the dummy driver, OSC tools, the
  # beat trackers we measure against, and the scorer
  jackd2 liblo-tools aubio-tools libqm-dsp-dev python3-mir-eval
  # a real MIDI clock sender over JACK MIDI, for the MIDI clock beat source's test
  jack-midi-clock
  # ffmpeg makes the M4A files the audio tests read
  ffmpeg
  # the web page's test: a real browser driven by WebDriver; three.js's BVHLoader as a real importer
  chromium chromium-driver python3-selenium nodejs
  # annotated training songs for the beat tracker's rhythm model (scripts/train_rhythm_model.sh, bench/)
  mma fluidsynth fluid-soundfont-gm bc
  # the Debian package (cpack -G DEB reads its dependencies with dpkg-shlibdeps and file) and the docs'
  # JSON schemas checked against what d2m writes (tests/install, tests/docs)
  dpkg-dev file python3-jsonschema
  # the documents' code blocks, run by tests/docs (the web API's walk-through)
  curl jq
)
# What building the training corpora needs on top (scripts/corpus/; the game-data packages the music comes
# from are installed by scripts/corpus/make_module_corpus.py itself).
# The beat network's training (scripts/train_beat_network.sh; a small run is a test): PyTorch on the CPU,
# libopenmpt for the tracker modules, MIDI parsing and rendering for the rest of the corpus.
TRAINING=(
  python3-torch python3-mido libopenmpt-dev libsndfile1-dev sox file python3-numpy python3-scipy
)
PACKAGES=("${RUNTIME[@]}")
if [ "${1:-}" != "--runtime" ]; then PACKAGES+=("${TESTING[@]}" "${TRAINING[@]}"); fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  # jackd2 asks whether to enable realtime priority; answer for it.
  echo "jackd2 jackd/tweak_rt_limits boolean false" | $SUDO debconf-set-selections
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -o DPkg::Lock::Timeout=900 -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The web page's VRM avatars: @pixiv/three-vrm from the npm registry, where `d2m serve --three-vrm` looks
# by default (never into the repository). 0.2.0 is built for three.js r108, the newest three-vrm whose
# three.js API Debian's libjs-three (r111) still has; 0.3 wants r113, 1.0 on a newer GLTFLoader.
THREE_VRM=0.2.0
THREE_VRM_PREFIX=/usr/local/share/d2m/npm
if grep -qs "\"version\": \"$THREE_VRM\"" "$THREE_VRM_PREFIX/node_modules/@pixiv/three-vrm/package.json"; then
  echo "setup: three-vrm $THREE_VRM present"
elif command -v npm >/dev/null; then
  $SUDO mkdir -p "$THREE_VRM_PREFIX"
  # Its peer three.js is Debian's: not installed from npm.
  $SUDO npm install --prefix "$THREE_VRM_PREFIX" --no-save --legacy-peer-deps --no-audit --no-fund --loglevel=error "@pixiv/three-vrm@$THREE_VRM" >/dev/null
  echo "setup: three-vrm $THREE_VRM installed in $THREE_VRM_PREFIX"
else
  echo "setup: no npm (the nodejs package): the web page will offer no avatar of your own" >&2
fi
echo "setup: done"
