#!/usr/bin/env bash
# The headless build's executable (what -DPACSTUDIO_BUILD_UI=OFF makes, and
# CI builds beside the studio's as pacstudio_headless): it links no GLFW,
# refuses the studio with a message that says why, renders through EGL even
# where a display exists, and its verbs run, the report figures drawn
# offscreen (plan --figure: PNG, SVG and CSV).
# Usage: tests/headless.sh BINARY. Exit 1 naming what failed.
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "headless test: $*"; exit 1; }
needed=$(readelf -d "$bin" | grep NEEDED) || fail "readelf found no dependencies in $bin"
if grep -qi glfw <<< "$needed"; then fail "the headless binary links GLFW: $needed"; fi
"$bin" --version | grep -q '^pacstudio ' || fail "--version printed nothing"
"$bin" gui > "$tmp/gui.out" 2>&1; rc=$?
[ $rc = 2 ] && grep -q "built without the studio" "$tmp/gui.out" || { cat "$tmp/gui.out"; fail "gui gave exit $rc, not a refusal (2)"; }
"$bin" > "$tmp/none.out" 2>&1; rc=$?
[ $rc = 2 ] && grep -q "built without the studio" "$tmp/none.out" || { cat "$tmp/none.out"; fail "no verb gave exit $rc, not a refusal (2)"; }
"$bin" --gfx window render --scene tabletop --out "$tmp/r" > "$tmp/win.out" 2>&1; rc=$?
[ $rc = 2 ] || { cat "$tmp/win.out"; fail "--gfx window gave exit $rc, not a refusal (2)"; }
# A display may exist here (the tests run under Xvfb too): the default is EGL all the same.
"$bin" render --scene tabletop --out "$tmp/render" > "$tmp/render.out" 2> "$tmp/render.err" || { cat "$tmp/render.err"; fail "render failed"; }
grep -q "with EGL" "$tmp/render.err" || { cat "$tmp/render.err"; fail "render did not say it used EGL"; }
[ -s "$tmp/render/rgb.png" ] || fail "render wrote no rgb.png"
"$bin" rollout --task push-easy --envs 0:2 --json > "$tmp/rollout.json" 2> "$tmp/rollout.err" || { cat "$tmp/rollout.err"; fail "rollout failed"; }
grep -q '"success_rate"' "$tmp/rollout.json" || fail "rollout printed no success rate"
"$bin" plan --target-success 0.8 --kl 3 --emp-cost 0.05 --rate 20 --figure "$tmp/plan.png" > "$tmp/plan.out" 2>&1 || { cat "$tmp/plan.out"; fail "plan failed"; }
for f in plan.png plan.svg plan.csv; do [ -s "$tmp/$f" ] || fail "plan --figure wrote no $f"; done
head -c 8 "$tmp/plan.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "plan.png is not a PNG"
grep -q "<svg" "$tmp/plan.svg" || fail "plan.svg is not an SVG"
echo "headless test: $bin links no GLFW, refuses the studio, and renders, rolls out and draws figures through EGL"
