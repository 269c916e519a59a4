#!/usr/bin/env bash
# One entry point for a fresh Debian machine:
#   tools/setup.sh demo   install what is missing, build, render the built-in demo
#   tools/setup.sh test   install what is missing, build, run the whole test suite,
#                         then every fuzz target for FUZZ_SECONDS (20) each
# BUILD_DIR (default build) and JOBS (default: all cores) may be set.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
mode="${1:-demo}"
build="${BUILD_DIR:-build}"
jobs="${JOBS:-$(nproc)}"
# The demo needs no browser; the tests drive Debian's chromium.
if [ "$mode" = demo ]; then GRIDLIGHT_BROWSER=0 bash tools/install_deps.sh; else bash tools/install_deps.sh; fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
case "$mode" in
  demo)
    cmake --build "$build" --target gridlight -j "$jobs" >/dev/null
    mkdir -p out
    "$build/gridlight" render demo -o out/demo.exr --png out/demo.png
    ;;
  test)
    cmake --build "$build" -j "$jobs"
    ctest --test-dir "$build" --output-on-failure --timeout 900
    # Every fuzz target for a short, fixed time (clang, ASan + UBSan; their
    # corpora, every input that ever crashed included, replay in ctest too).
    JOBS="$jobs" bash tools/fuzz.sh "${FUZZ_SECONDS:-20}"
    ;;
  *)
    echo "usage: tools/setup.sh demo|test" >&2
    exit 2
    ;;
esac
