#!/usr/bin/env bash
# The installed pacstudio, as a user runs it after `cmake --install`: into a
# temporary prefix, then from a folder outside the checkout and the build,
# with no PACSTUDIO_ASSETS: --version, a render (whose assets must come from
# PREFIX/share/pacstudio/assets), a rollout and the bound calculator; the
# binary must name no build folder in its run path, and the desktop file,
# the icon and the docs must be in their places.
# Usage: tests/install.sh CMAKE BUILD_DIR VERSION. Exit 1 naming what failed.
set -u
cmake=$1 build=$(cd "$2" && pwd) version=$3
checkout=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "install test: $*"; exit 1; }
"$cmake" --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" 2>&1 || { cat "$tmp/install.log"; fail "cmake --install failed"; }
bin="$tmp/prefix/bin/pacstudio"
cd "$tmp" || exit 2
run() { env -u PACSTUDIO_ASSETS -u DISPLAY -u WAYLAND_DISPLAY "$bin" "$@"; }
[ "$(run --version)" = "pacstudio $version" ] || fail "--version printed '$(run --version)'"
run --log-level debug --gfx egl render --scene tabletop --out "$tmp/render" 2> "$tmp/render.err" > /dev/null || { cat "$tmp/render.err"; fail "render failed"; }
grep -qF "assets: $tmp/prefix/share/pacstudio/assets (installed beside the binary)" "$tmp/render.err" ||
  { cat "$tmp/render.err"; fail "render did not take its assets from the prefix"; }
[ -s "$tmp/render/rgb.png" ] && [ -s "$tmp/render/depth.tiff" ] || fail "render wrote no images"
run --gfx egl rollout --task grasp --envs 0:3 --json > "$tmp/rollout.json" 2> "$tmp/rollout.err" || { cat "$tmp/rollout.err"; fail "rollout failed"; }
grep -q '"success_rate"' "$tmp/rollout.json" || { cat "$tmp/rollout.json"; fail "rollout printed no success rate"; }
run bound --kl 2 --emp-cost 0.1 --n-envs 1000 --samples 10 --json > "$tmp/bound.json" 2> "$tmp/bound.err" || { cat "$tmp/bound.err"; fail "bound failed"; }
grep -q '"c_bound"' "$tmp/bound.json" || { cat "$tmp/bound.json"; fail "bound printed no cost bound"; }
if readelf -d "$bin" | grep -E 'R(UN)?PATH' | grep -qF "$build"; then fail "the installed binary's run path names the build folder"; fi
for f in share/applications/pacstudio.desktop share/icons/hicolor/scalable/apps/pacstudio.svg share/doc/pacstudio/README.md \
         share/doc/pacstudio/LICENSE share/doc/pacstudio/docs/ARCHITECTURE.md share/pacstudio/assets/shaders; do
  [ -e "$tmp/prefix/$f" ] || fail "PREFIX/$f is not installed"
done
cp -r "$checkout/tests/consumer" "$tmp/consumer"
"$cmake" -S "$tmp/consumer" -B "$tmp/consumer-build" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$tmp/consumer.log" 2>&1 || { cat "$tmp/consumer.log"; fail "the consumer project did not configure against the package"; }
if grep -rqF -e "$checkout" -e "$build" "$tmp/consumer-build/CMakeFiles/consumer.dir/flags.make" "$tmp/consumer-build/CMakeFiles/consumer.dir/link.txt"; then
  fail "the consumer's compile or link names the checkout or the build folder, not the prefix"
fi
"$cmake" --build "$tmp/consumer-build" > "$tmp/consumer-build.log" 2>&1 || { cat "$tmp/consumer-build.log"; fail "the consumer project did not build"; }
PACSTUDIO_ASSETS="$tmp/prefix/share/pacstudio/assets" "$tmp/consumer-build/consumer" > "$tmp/consumer.out" 2>&1 ||
  { cat "$tmp/consumer.out"; fail "the consumer failed"; }
grep -q "^bound: " "$tmp/consumer.out" && grep -q "^rollout: push-easy test env 0, expert: success" "$tmp/consumer.out" ||
  { cat "$tmp/consumer.out"; fail "the consumer printed no bound or no successful rollout"; }
echo "install test: the installed binary runs from $tmp/prefix, and a project builds against its CMake package"
