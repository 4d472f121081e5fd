#!/usr/bin/env bash
# The practitioner's problem beside the seed: solve yue2002-frm3-settle (a B-spline plan over the
# seed's 2.0 s with a residual-vibration limit on every payload of 0.08-0.12 kg), then the
# input shapers at the same duration (--equal-duration) and at their shortest within the limits
# (--min-time), and the plan and those shapers re-simulated over payloads of 0.08-0.12 kg.
# Writes results/yue2002-frm3-settle/{solve,baselines,robustness}/.
set -euo pipefail
cd "$(dirname "$0")/.."
fp=${FLEXPLAN:-./build/flexplan}
out=results/yue2002-frm3-settle
# Exit 1 (the iteration budget ended before convergence) still leaves a run to study; 2 and up do not.
status=0
$fp solve yue2002-frm3-settle --out $out/solve --quiet || status=$?
if (( status > 1 )); then exit "$status"; fi
$fp baselines yue2002-frm3-settle --run $out/solve --equal-duration --min-time --out $out/baselines
$fp robustness $out/solve --vary robot.payload.mass=0.08:0.12:9 --baselines --equal-duration --out $out/robustness
