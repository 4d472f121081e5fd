#!/usr/bin/env bash
# Measures the speed-up of an MPI sweep from 1 to 2 ranks (and more: FLEXPLAN_RANKS="1 2 4") on
# the machine it runs on and writes results/benchmarks/mpi_sweep_speedup.txt: wall seconds per
# rank count, the ratio to one rank and the load average before each run (a shared machine shows
# it). The sweep: the flagship arm (yue2002-frm3) with one element per link, solved by a small GA
# (population 8, 3 generations, one thread) over FLEXPLAN_SWEEP_CASES payload masses (default 24:
# a short sweep measures MPI start-up more than the work); each rank count in a fresh folder.
#   FLEXPLAN_BUILD_DIR=dir   build directory (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FLEXPLAN_BUILD_DIR:-build}"
ranks="${FLEXPLAN_RANKS:-1 2}"
[[ -x "$build/flexplan" ]] || cmake --build "$build" --target flexplan -j"$(nproc)" > /dev/null
mpirun=(mpirun --oversubscribe)
[[ $(id -u) == 0 ]] && mpirun+=(--allow-run-as-root)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(sweep yue2002-frm3 --quiet --optimizer ga
      --set 'optimizer.options={population: 8, generations: 3, threads: 1}'
      --set simulation.output_dt=0.01
      --grid "robot.payload.mass=0.05:0.2:${FLEXPLAN_SWEEP_CASES:-24}")
for i in 0 1 2; do args+=(--set "robot.links[$i].elements=1"); done
mkdir -p results/benchmarks
out=results/benchmarks/mpi_sweep_speedup.txt
{
  echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(uname -srm), nproc $(nproc)"
  echo "# flexplan ${args[*]}"
  printf "%-6s %10s %8s  %s\n" ranks "wall [s]" speed-up "load average before"
  base=""
  for n in $ranks; do
    load=$(cut -d' ' -f1-3 /proc/loadavg)
    start=$(date +%s.%N)
    "${mpirun[@]}" -np "$n" "$build/flexplan" "${args[@]}" --out "$work/np$n" > /dev/null
    wall=$(awk -v a="$(date +%s.%N)" -v b="$start" 'BEGIN { print a - b }')
    [[ -z "$base" ]] && base=$wall
    printf "%-6s %10.2f %8.2f  %s\n" "$n" "$wall" "$(awk -v a="$base" -v b="$wall" 'BEGIN { print a / b }')" "$load"
  done
} | tee "$out"
echo "written: $out"
