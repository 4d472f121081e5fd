#!/usr/bin/env bash
# Builds and runs the seed-case benchmark (bench/seed_benchmark.cpp) and writes its output,
# Google Benchmark's table and the ratio table, to results/benchmarks/seed_benchmark.txt.
#   FLEXPLAN_BUILD_DIR=dir   build directory to use (default: build; made by scripts/build.sh
#                            when it does not exist yet)
#   FLEXPLAN_BENCH_QUICK=1   20 GA generations in (e) instead of the seed's 200
# Extra arguments go to the benchmark program, e.g. --benchmark_filter='BM_[ABC]'.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FLEXPLAN_BUILD_DIR:-build}"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  if [[ "$build" == build ]]; then
    ./scripts/build.sh
  else
    ./scripts/install-deps.sh
    cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3
  fi
fi
cmake -S . -B "$build" > /dev/null  # an older build may predate bench/
cmake --build "$build" --target seed_benchmark -j"$(nproc)"
mkdir -p results/benchmarks
out=results/benchmarks/seed_benchmark.txt
{
  echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(uname -srm), nproc $(nproc)," \
       "FLEXPLAN_BENCH_QUICK=${FLEXPLAN_BENCH_QUICK:-0}"
  "$build/bench/seed_benchmark" --benchmark_color=false "$@" 2>&1
} | tee "$out"
echo "written: $out"
