#!/usr/bin/env bash
# CI job (.ci/run): the libraries and the fast test programs built with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan/), then run; any report fails the job. The same build
# carries libFuzzer's coverage instrumentation, so scripts/fuzz.sh reuses it.
#
# Kept small so that .ci/run stays within 30 min on 2 cores: the layers below the robots
# (integrators_tests, planning_tests); the robot contract and the command tests run in the
# ordinary build (scripts/test.sh). FLEXPLAN_SANITIZER_FILTER narrows or widens the gtest filter.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
flags="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DFLEXPLAN_BUILD_PYTHON=OFF -DFLEXPLAN_BUILD_BENCHMARKS=OFF -DFLEXPLAN_BUILD_FUZZERS=ON \
  -DFLEXPLAN_WITH_PAGMO=OFF -DFLEXPLAN_WITH_MPI=OFF \
  -DPython3_EXECUTABLE=/usr/bin/python3 "${launcher[@]}" >/dev/null
cmake --build build-asan -j"$(nproc)" --target integrators_tests planning_tests problem_loader_fuzzer

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The slow studies (whole sweeps and comparisons) add minutes under the sanitizers and nothing
# that the solver and loader tests do not already reach.
filter="${FLEXPLAN_SANITIZER_FILTER:--*Sweep*:*Compare*}"
start=$SECONDS
./build-asan/tests/integrators_tests --gtest_brief=1
./build-asan/tests/planning_tests --gtest_brief=1 --gtest_filter="$filter"
echo "sanitizers: integrators_tests and planning_tests clean under ASan+UBSan in $((SECONDS - start)) s"
