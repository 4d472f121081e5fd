#!/usr/bin/env bash
# Builds flexplan and runs the whole test suite (GoogleTest and the Python tests through ctest).
# A compiler warning fails the run (FLEXPLAN_ALLOW_WARNINGS=1 lets it pass): the build is kept
# warning-free under -Wall -Wextra, and -Werror is not an option with GCC 12 at -O3 (its false
# -Wrestrict/-Wstringop-overflow reports in library headers would stop the build, not the run).
set -euo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
./scripts/build.sh 2>&1 | tee "$log"
if [ "${FLEXPLAN_ALLOW_WARNINGS:-0}" != 1 ] && grep -q "warning:" "$log"; then
  echo "test: the build printed compiler warnings (treated as errors):"
  grep "warning:" "$log" | sort | uniq -c | head -40
  exit 1
fi
ctest --test-dir build --output-on-failure -j"$(nproc)"
