#!/usr/bin/env bash
# Builds and runs bench/gough_stewart_benchmark.cpp (the hexapod's inverse dynamics: recursive form, regressor form,
# split, forward dynamics, allocations; ratios from the same run) and writes its output to
# results/benchmarks/gough_stewart_benchmark.txt. Extra arguments go to the benchmark program.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FLEXPLAN_BUILD_DIR:-build}"
[[ -f "$build/CMakeCache.txt" ]] || ./scripts/build.sh
cmake -S . -B "$build" > /dev/null
cmake --build "$build" --target gough_stewart_benchmark -j"$(nproc)"
mkdir -p results/benchmarks
out=results/benchmarks/gough_stewart_benchmark.txt
{
  echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(uname -srm), nproc $(nproc)"
  "$build/bench/gough_stewart_benchmark" --benchmark_color=false --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true "$@" 2>&1
} | tee "$out"
echo "written: $out"
