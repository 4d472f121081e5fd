#!/usr/bin/env bash
# CI job (.ci/run): the libraries and the fast test programs built with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan/), then run; any report fails the job. The same build
# carries libFuzzer's coverage instrumentation, so scripts/fuzz.sh reuses it.
#
# Kept to the fast subset so that .ci/run stays within 30 min on 2 cores: the libraries at -O0
# (half the compile time of -O1: the libraries' cost is template instantiation, not
# optimization), the integrator tests, and the fuzzer (scripts/fuzz.sh), which drives the problem
# loader and every robot kind's checks under the same sanitizers. FLEXPLAN_SANITIZER_FULL=1 adds
# the planning tests (363 run clean; about 6 more minutes); FLEXPLAN_SANITIZER_FILTER narrows or
# widens their gtest filter. The robot contract and the command tests run in the ordinary build
# (scripts/test.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
flags="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS_DEBUG="-O0 -g1" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DFLEXPLAN_BUILD_PYTHON=OFF -DFLEXPLAN_BUILD_BENCHMARKS=OFF -DFLEXPLAN_BUILD_FUZZERS=ON \
  -DFLEXPLAN_WITH_PAGMO=OFF -DFLEXPLAN_WITH_MPI=OFF \
  -DPython3_EXECUTABLE=/usr/bin/python3 "${launcher[@]}" >/dev/null
full="${FLEXPLAN_SANITIZER_FULL:-0}"
targets=(integrators_tests problem_loader_fuzzer)
[ "$full" = 1 ] && targets+=(planning_tests)
log=$(mktemp)
trap 'rm -f "$log"' EXIT
cmake --build build-asan -j"$(nproc)" --target "${targets[@]}" 2>&1 | tee "$log"
# clang's warnings are errors here as GCC's are in scripts/test.sh.
if [ "${FLEXPLAN_ALLOW_WARNINGS:-0}" != 1 ] && grep -q "warning:" "$log"; then
  echo "sanitizers: the clang build printed compiler warnings (treated as errors):"
  grep "warning:" "$log" | sort | uniq -c | head -40
  exit 1
fi

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
start=$SECONDS
./build-asan/tests/integrators_tests --gtest_brief=1
if [ "$full" = 1 ]; then
  # The slow studies (whole sweeps and comparisons) add minutes under the sanitizers and nothing
  # that the solver and loader tests do not already reach.
  filter="${FLEXPLAN_SANITIZER_FILTER:--*Sweep*:*Compare*}"
  ./build-asan/tests/planning_tests --gtest_brief=1 --gtest_filter="$filter"
fi
echo "sanitizers: ${targets[*]} built; tests clean under ASan+UBSan in $((SECONDS - start)) s"
