#!/usr/bin/env bash
# The install and the Debian package, as a user gets them:
# - `cmake --install` into a temporary prefix, the prefix moved elsewhere, then d2m run from / with the
#   source and build trees out of its reach (hidden by an empty bind mount in a private mount namespace
#   where that is allowed, i.e. as root; otherwise only the folders it reports are checked): --version,
#   `d2m demo` finds the shipped motion library in the moved prefix's share/d2m, and an M4A is decoded
#   through the FFmpeg module in its lib/ folder;
# - `cpack -G DEB` makes a package whose Depends name the libraries d2m links and the ones it loads;
# - with D2M_TEST_DEB_INSTALL=1 (scripts/test.sh sets it on CI's throwaway machine, which runs as root):
#   `apt-get install ./d2m_*.deb`, `d2m --version` from the PATH, then `dpkg --purge d2m`.
# test_install.sh BUILD_DIR SOURCE_DIR VERSION
set -euo pipefail
build=$(realpath "$1")
source=$(realpath "$2")
version=$3
tmp=$(mktemp -d /tmp/d2m-install-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "test_install: FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
for f in bin/d2m bin/d2m-stage share/d2m/motions/cmu-salsa/d2m-manifest.json share/doc/d2m/copyright share/doc/d2m/THIRD_PARTY.md; do
  [ -e "$tmp/prefix/$f" ] || fail "the install has no $f"
done
[ -n "$(find "$tmp/prefix" -path '*/lib*/d2m/d2m_ffmpeg.so')" ] || fail "the install has no lib/d2m/d2m_ffmpeg.so"
# Moved: nothing may depend on the prefix it was installed into.
mv "$tmp/prefix" "$tmp/moved"
moved=$tmp/moved
mkdir -p "$tmp/out" "$tmp/home" "$tmp/empty"

# The checks, run from / with a fresh HOME; the source tree (and the build tree inside it, or beside it)
# hidden where the machine lets us.
cat > "$tmp/run.sh" <<EOT
set -euo pipefail
cd /
export HOME=$tmp/home XDG_CACHE_HOME=$tmp/home/.cache
unset DISPLAY
v=\$($moved/bin/d2m --version)
[ "\$v" = "d2m $version" ] || { echo "d2m --version says '\$v', the project is $version" >&2; exit 1; }
$moved/bin/d2m demo -o $tmp/out/demo > $tmp/out/demo.log
grep -F "motion library: $moved/share/d2m/motions/cmu-salsa," $tmp/out/demo.log >/dev/null ||
  { echo "d2m demo did not use the moved prefix's motion library:" >&2; cat $tmp/out/demo.log >&2; exit 1; }
[ -s $tmp/out/demo/demo-dance.bvh ] || { echo "d2m demo wrote no dance" >&2; exit 1; }
if [ -s $tmp/out/song.m4a ]; then
  $moved/bin/d2m beats $tmp/out/song.m4a > $tmp/out/beats.txt
  [ \$(wc -l < $tmp/out/beats.txt) -gt 10 ] || { echo "d2m beats read no beats from the M4A" >&2; exit 1; }
fi
EOT
# An M4A needs the FFmpeg module: made with the ffmpeg program (a test package) from the demo song.
"$build/d2m" demo-song -o "$tmp/out/song.wav" >/dev/null
if command -v ffmpeg >/dev/null; then ffmpeg -loglevel error -y -t 12 -i "$tmp/out/song.wav" "$tmp/out/song.m4a"; fi

hidden=""
if [ "$(id -u)" -eq 0 ] && unshare --mount --propagation private true 2>/dev/null; then
  # The build tree first: it may lie inside the source tree.
  for d in "$build" "$source"; do hidden+="mount --bind $tmp/empty $d && "; done
  unshare --mount --propagation private bash -c "${hidden} bash $tmp/run.sh" || fail "the moved install did not run (source and build trees hidden)"
  echo "test_install: the moved install ran from / with $source and $build hidden"
else
  bash "$tmp/run.sh" || fail "the moved install did not run"
  echo "test_install: the moved install ran from / (not root: the source tree stayed visible; the folders it used were checked)"
fi

# The Debian package.
(cd "$build" && cpack -G DEB -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1) || { cat "$tmp/cpack.log" >&2; fail "cpack -G DEB failed"; }
deb=$(ls "$tmp"/pkg/d2m_*.deb)
depends=$(dpkg-deb -f "$deb" Depends)
for want in libc6 libstdc++6 libsndfile1 libsamplerate0 libjack libportaudio2 liblo7 libglfw3 libavcodec libcpp-httplib libkissfft-float libjs-three; do
  grep -q "$want" <<<"$depends" || fail "the package's Depends lack $want: $depends"
done
contents=$(dpkg-deb -c "$deb")
for f in ./usr/bin/d2m ./usr/bin/d2m-stage ./usr/share/d2m/motions/cmu-salsa/d2m-manifest.json ./usr/share/doc/d2m/copyright; do
  grep -q " $f\$" <<<"$contents" || fail "the package lacks $f"
done
grep -q "/d2m/d2m_ffmpeg.so\$" <<<"$contents" || fail "the package lacks d2m_ffmpeg.so"
echo "test_install: $(basename "$deb"): Depends: $depends"

if [ "${D2M_TEST_DEB_INSTALL:-0}" = 1 ]; then
  if dpkg-query -W -f='${Status}' d2m 2>/dev/null | grep -q "install ok installed"; then
    fail "a d2m package is installed already: not replacing it"
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq -o DPkg::Lock::Timeout=900 "$deb" >"$tmp/apt.log" 2>&1 ||
    { cat "$tmp/apt.log" >&2; fail "apt-get install of the package failed"; }
  v=$(cd / && /usr/bin/d2m --version) || { dpkg --purge d2m >/dev/null; fail "the installed d2m --version failed"; }
  dpkg --purge d2m >/dev/null
  [ "$v" = "d2m $version" ] || fail "the installed d2m --version says '$v'"
  [ ! -e /usr/bin/d2m ] || fail "dpkg --purge left /usr/bin/d2m"
  echo "test_install: the package installed with apt-get, ran d2m --version ($v) and was removed"
fi
echo "test_install: ok"
