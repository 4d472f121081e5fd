#!/usr/bin/env bash
# Input-shaping baselines of the seed case against its optimized plan: the straight-line quintic
# and the quintic convolved with ZV, ZVD, ZVDD and EI shapers (designed on the lowest, and on the
# two lowest, locked-joint modes at the start, mid and goal postures), each simulated with the
# seed's model to 1 s after its arrival, next to the plan of results/yue2002-frm3/solve (solve it
# first: scripts/run-main.sh), with the fair rows (each shaper lasting the plan's duration, and
# each shaper's shortest limit-respecting motion), and the plan and the shapers re-simulated on
# payloads of 0.08-0.12 kg (±20 %). Writes results/yue2002-frm3-baselines/{,two-modes/}baselines.{md,csv,png}
# and results/yue2002-frm3-baselines/robustness/robustness.{csv,png}.
set -euo pipefail
cd "$(dirname "$0")/.."
fp=${FLEXPLAN:-./build/flexplan}
run=results/yue2002-frm3/solve
plan=()
if [[ -f $run/summary.json ]]; then plan=(--run "$run"); else echo "note: no $run yet; baselines without the plan" >&2; fi
$fp baselines yue2002-frm3 --out results/yue2002-frm3-baselines --equal-duration --min-time "${plan[@]}"
$fp baselines yue2002-frm3 --modes 2 --out results/yue2002-frm3-baselines/two-modes "${plan[@]}"
if [[ -f $run/summary.json ]]; then
  $fp robustness "$run" --vary robot.payload.mass=0.08:0.12:9 --baselines --out results/yue2002-frm3-baselines/robustness
fi
