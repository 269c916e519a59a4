#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, -fsanitize=fuzzer,address,undefined)
# in build-fuzz/ and runs each in turn for SECONDS (default 20), starting
# from its committed corpus. New inputs go to build-fuzz/corpus/<target>/ (the
# committed corpus is only read); a finding stops the script with the
# target's name, and its input is in build-fuzz/artifacts/<target>/: add it
# to tests/fuzz/corpus/<target>/ with the fix. Prints executions and coverage
# per target.
#   tools/fuzz.sh [SECONDS] [TARGET ...]      JOBS: build jobs (default: all cores)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
seconds="${1:-20}"
shift || true
build="${FUZZ_BUILD_DIR:-build-fuzz}"
command -v clang++ >/dev/null || { echo "fuzz: needs clang++ (apt install clang)" >&2; exit 1; }
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRIDLIGHT_FUZZ=ON \
  -DGRIDLIGHT_TESTS=OFF -DGRIDLIGHT_BENCH=OFF >/dev/null
cmake --build "$build" --target fuzz_targets -j "${JOBS:-$(nproc)}" >/dev/null
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in tests/fuzz/fuzz_*.cpp; do t="$(basename "$f" .cpp)"; targets+=("${t#fuzz_}"); done
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
printf "%-16s %10s %8s %8s %s\n" target executions exec/s cov features
for t in "${targets[@]}"; do
  work="$build/corpus/$t"
  art="$build/artifacts/$t"
  mkdir -p "$work" "$art"
  log="$build/fuzz-$t.log"
  if ! "$build/tests/fuzz/fuzz_$t" "$work" "tests/fuzz/corpus/$t" -max_total_time="$seconds" -timeout=20 \
      -rss_limit_mb=2048 -max_len=1048576 -print_final_stats=1 -artifact_prefix="$art/" > "$log" 2>&1; then
    echo "fuzz: $t: FINDING (log $log, input in $art/):" >&2
    grep -E "ERROR|runtime error|SUMMARY|Test unit written" "$log" | head -8 >&2
    exit 1
  fi
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")"
  cov="$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)"
  ft="$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)"
  printf "%-16s %10s %8s %8s %s\n" "$t" "$execs" "$rate" "${cov:-?}" "${ft:-?}"
done
