#!/usr/bin/env bash
# CI job: fuzzes the problem loader and --set overrides (fuzz/problem_loader_fuzzer.cpp) under
# AddressSanitizer for FLEXPLAN_FUZZ_RUNS executions (default 100000) or FLEXPLAN_FUZZ_SECONDS
# (default 300, a safety stop), from the committed seed corpus, with a fixed random seed
# (FLEXPLAN_FUZZ_SEED, default 1): the same inputs on every machine, so a run that is clean here
# is clean in CI, and a finding can be replayed. Longer hunts: another seed and more runs.
# Any crash, leak, timeout or unexpected
# exception fails the job and leaves the input as build-asan/fuzz/crash-*.
# Needs the sanitizer build: scripts/sanitizers.sh (run first by .ci/run) creates it.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build-asan/fuzz/problem_loader_fuzzer ] || cmake --build build-asan --target problem_loader_fuzzer

runs="${FLEXPLAN_FUZZ_RUNS:-100000}"
seconds="${FLEXPLAN_FUZZ_SECONDS:-300}"
seed="${FLEXPLAN_FUZZ_SEED:-1}"
work=build-asan/fuzz/corpus
rm -rf "$work"  # a fresh scratch corpus: the run depends on the seed and the committed corpus only
mkdir -p "$work"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
rm -f build-asan/fuzz/crash-* build-asan/fuzz/leak-* build-asan/fuzz/timeout-* build-asan/fuzz/oom-*
# New inputs go to the scratch corpus; the committed one is only read.
status=0
./build-asan/fuzz/problem_loader_fuzzer -seed="$seed" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=8192 -dict=fuzz/problem_loader.dict -artifact_prefix=build-asan/fuzz/ -print_final_stats=1 \
  "$work" fuzz/corpus/problem_loader >build-asan/fuzz/last-run.log 2>&1 || status=$?
executed=$(grep -o 'stat::number_of_executed_units: *[0-9]*' build-asan/fuzz/last-run.log | grep -o '[0-9]*$' || true)
if [ "$status" -ne 0 ] || [ -z "$executed" ]; then
  tail -n 40 build-asan/fuzz/last-run.log
  echo "fuzz: FAILED (exit $status; log build-asan/fuzz/last-run.log, input build-asan/fuzz/crash-*)"
  exit 1
fi
echo "fuzz: $executed executions (budget $runs runs or $seconds s), no crash, leak or timeout"
