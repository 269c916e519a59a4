#!/usr/bin/env bash
# Renders a fixed set of scenes with this checkout's gridlight and with the
# one built from an earlier commit, and compares the images bit for bit
# (RGBA, Z and N channels of the EXR files). Used to show that a refactoring
# changed no image. The preintegrated cases need a base that knows that
# model (e.g. 167877e); with 39c5d1c they are skipped.
#   tools/compare_renders.sh [BASE_REV] [BUILD_DIR]
# BASE_REV defaults to 39c5d1c (before the library redesign); it is built once
# into build-base-<rev>/ (a git worktree plus its build). Needs ../shared.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rev="${1:-39c5d1c}"
build="${2:-$here/build}"
shared="$(cd "$here/../shared" 2>/dev/null && pwd)" || { echo "compare_renders: needs ../shared beside the checkout" >&2; exit 1; }
new="$build/gridlight"
[ -x "$new" ] || { echo "compare_renders: build first: cmake --build $build --target gridlight" >&2; exit 1; }

base_dir="$here/build-base-$rev"
old="$base_dir/build/gridlight"
if [ ! -x "$old" ]; then
  echo "compare_renders: building $rev in $base_dir (once)" >&2
  rm -rf "$base_dir"
  mkdir -p "$base_dir"
  git -C "$here" archive "$rev" | tar -x -C "$base_dir" --one-top-level=src
  cmake -S "$base_dir/src" -B "$base_dir/build" -DCMAKE_BUILD_TYPE=Release -DGRIDLIGHT_TESTS=OFF \
    -DGRIDLIGHT_BENCH=OFF >/dev/null
  cmake --build "$base_dir/build" --target gridlight -j "$(nproc)" >/dev/null
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/tf.json" <<'JSON'
{ "range": "auto", "color": [[0, 1, 0, 0], [1, 0, 0, 1]],
  "opacity": [[0, 0.02], [0.5, 0.4], [1, 0.05]], "unit_distance": "auto" }
JSON

bf="$shared/scenes/bluntfin_anchor.json"
post="$shared/scenes/post_anchor.json"
# name | scene | extra arguments (the demo scene now defaults to the preintegrated
# model, which 39c5d1c does not know: its cases pin the averaged model)
cases=(
  "bluntfin-512|$bf|"
  "bluntfin-exact|$bf|--set render.optical_model=exact"
  "bluntfin-double|$bf|--set render.precision=double --set image.width=256 --set image.height=256"
  "bluntfin-spp4-tile8|$bf|--set image.samples_per_pixel=4 --set render.tile=8 --set image.width=256 --set image.height=256"
  "bluntfin-perspective|$bf|--set camera.projection=perspective --set camera.view_angle=35"
  "bluntfin-wall|$bf|--set walls=[{\"block\":0,\"surface\":\"jmin\",\"color\":[0.9,0.6,0.3]}] --set render.termination=1"
  "bluntfin-auto-camera|$bf|--set camera={} --set image.width=300 --set image.height=200"
  "post-512|$post|"
  "post-exact-double|$post|--set render.optical_model=exact --set render.precision=double --set image.width=256 --set image.height=256"
  "demo|demo|--set render.optical_model=averaged"
  "demo-perspective-inside|demo|--set render.optical_model=averaged --set camera={\"projection\":\"perspective\",\"position\":[0.2,0.1,0.3],\"focal_point\":[0.2,0.1,-1],\"view_angle\":70}"
)
fail=0
n=0
# One case "name|scene|extra arguments": render it with both builds, compare.
compare_case() {
  local name scene extra
  IFS='|' read -r name scene extra <<< "$1"
  # shellcheck disable=SC2086
  "$old" render "$scene" -o "$work/$name-old.exr" --aux -q $extra >/dev/null
  # shellcheck disable=SC2086
  "$new" render "$scene" -o "$work/$name-new.exr" --aux -q $extra >/dev/null
  n=$((n + 1))
  if cmp -s "$work/$name-old.exr" "$work/$name-new.exr"; then
    echo "identical  $name"
  else
    echo "DIFFERENT  $name"
    fail=1
  fi
}
for c in "${cases[@]}"; do compare_case "$c"; done
# The preintegrated model (the default since 2890994): compared only when the
# base revision knows it (39c5d1c does not; pass a later one, e.g. 167877e).
P="--set render.optical_model=preintegrated"
pre_cases=(
  "pre-bluntfin|$bf|$P"
  "pre-post|$post|$P"
  "pre-bluntfin-double|$bf|$P --set render.precision=double --set image.width=256 --set image.height=256"
  "pre-bluntfin-spp4-tile8|$bf|$P --set image.samples_per_pixel=4 --set render.tile=8 --set image.width=256 --set image.height=256"
  "pre-bluntfin-perspective|$bf|$P --set camera.projection=perspective --set camera.view_angle=35"
  "pre-demo|demo|"
  "pre-demo-perspective-inside|demo|--set camera={\"projection\":\"perspective\",\"position\":[0.2,0.1,0.3],\"focal_point\":[0.2,0.1,-1],\"view_angle\":70}"
)
if "$old" render demo -o "$work/probe.exr" -q $P >/dev/null 2>&1; then
  for c in "${pre_cases[@]}"; do compare_case "$c"; done
else
  echo "skipped    ${#pre_cases[@]} preintegrated cases: $rev does not know the model" >&2
fi
# Two-phase: one view, the scene's and another transfer function, re-composited.
for tool in old new; do
  bin="$old"; [ "$tool" = new ] && bin="$new"
  "$bin" render "$bf" --tf "$work/tf.json" --tf "$work/tf.json" -o "$work/tf-$tool-%d.exr" --aux -q >/dev/null
done
for i in 0 1; do
  n=$((n + 1))
  if cmp -s "$work/tf-old-$i.exr" "$work/tf-new-$i.exr"; then echo "identical  bluntfin-two-phase-$i"
  else echo "DIFFERENT  bluntfin-two-phase-$i"; fail=1; fi
done
if [ $fail -eq 0 ]; then
  echo "all $n images bit-identical to $rev"
else
  echo "some images differ from $rev" >&2
fi
exit $fail
