#!/usr/bin/env bash
# Installs every Debian 12 package d2m needs to build, test and run, non-interactively.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

PACKAGES=(
  # build
  cmake ninja-build g++ pkg-config clang libclang-rt-14-dev
  # libraries named by the design, and the well-kept ones we use instead of writing our own
  libeigen3-dev libkissfft-dev libboost-dev portaudio19-dev libjack-jackd2-dev libglfw3-dev libgl-dev
  libsndfile1-dev libsamplerate0-dev libcli11-dev nlohmann-json3-dev libstb-dev zlib1g-dev liblo-dev
  # the web application: its HTTP server, and three.js for its page (served from disk, no CDN)
  libcpp-httplib-dev libjs-three
  libgtest-dev libgmock-dev libbenchmark-dev
  # real services and peers the tests and benches start: JACK with the dummy driver, an X server,
  # OSC tools, the beat trackers we measure against, and the scorer
  jackd2 xvfb xauth libgl1-mesa-dri liblo-tools aubio-tools libqm-dsp-dev python3-mir-eval
  # the web page's test: a real browser driven by WebDriver
  chromium chromium-driver python3-selenium
  # annotated training songs for the beat tracker's rhythm model (scripts/train_rhythm_model.sh, bench/)
  mma fluidsynth fluid-soundfont-gm bc
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
# jackd2 asks whether to enable realtime priority; answer for it.
echo "jackd2 jackd/tweak_rt_limits boolean false" | $SUDO debconf-set-selections
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
