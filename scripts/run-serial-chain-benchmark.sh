#!/usr/bin/env bash
# Builds and runs bench/serial_chain_benchmark.cpp (our RNEA, FK, Jacobian and mass matrix against
# Orocos KDL on the same PUMA-560 states, ratios from the same run) and writes its output to
# results/benchmarks/serial_chain_benchmark.txt. Extra arguments go to the benchmark program.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FLEXPLAN_BUILD_DIR:-build}"
[[ -f "$build/CMakeCache.txt" ]] || ./scripts/build.sh
cmake -S . -B "$build" > /dev/null
cmake --build "$build" --target serial_chain_benchmark -j"$(nproc)"
mkdir -p results/benchmarks
out=results/benchmarks/serial_chain_benchmark.txt
{
  echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(uname -srm), nproc $(nproc)"
  "$build/bench/serial_chain_benchmark" --benchmark_color=false --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true "$@" 2>&1
} | tee "$out"
echo "written: $out"
