#!/usr/bin/env bash
# Configures and builds flexplan (Release) into ./build after installing the dependencies.
# Arguments are build targets (default: everything, tests included); the main job
# (scripts/run-main.sh) builds only the command. Ninja when present (install-deps.sh installs
# it), ccache when present (a rebuild then costs seconds).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
generator=()
if [ ! -f build/CMakeCache.txt ] && command -v ninja >/dev/null; then generator=(-G Ninja); fi
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 "${launcher[@]}" >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j"$(nproc)" "${targets[@]}"
