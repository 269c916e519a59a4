#!/usr/bin/env bash
# Reproduces bench/results/accuracy-<host>.md: builds and runs bench_accuracy
# (every model x spp x tile x precision x termination on both anchor scenes).
#   bench/run_accuracy.sh [BUILD_DIR] [REPEAT]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
repeat="${2:-5}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target bench_accuracy -j "$(nproc)" >/dev/null
mkdir -p "$here/bench/results"
host="$(hostname -s 2>/dev/null || echo machine)"
"$build/bench/bench_accuracy" --repeat "$repeat" --out "$here/bench/results/accuracy-$host.md"
