#!/usr/bin/env bash
# Regenerates results/yue2002-frm3/compare/ (every optimizer on equal terms: same starts, same
# tolerance, same wall-clock budget per run) and results/yue2002-frm3/sweep/ (segment duration ×
# payload mass, solved by the file's SLSQP with exact gradients), with their tables and plots.
# Run after scripts/build.sh. Takes about 15 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
fp=./build/flexplan
out=results/yue2002-frm3
rm -rf "$out/compare" "$out/sweep"
# Local solvers start from the file's start point (run 0) and one start perturbed by ±2 % of each
# range (run 1); the GA runs with seeds 1 and 2. 45 s per run, one thread each.
$fp compare yue2002-frm3 --optimizers ipopt,nlopt:LD_SLSQP,nlopt:LN_COBYLA,ga --runs 2 \
  --budget seconds=45 --perturbation 0.02 --option ga:population=24 --quiet --out "$out/compare"
# 3 × 3 cases, 15 SLSQP iterations each, two cases at a time; the objective looks at the whole
# motion (objective.window null) since the durations vary (the file's window is its 2 s motion).
$fp sweep yue2002-frm3 --quiet -j 2 --plot --set 'optimizer.options={maxeval: 15}' --set 'objective.window=~' \
  --grid 'trajectory.segment_durations=[0.8, 0.8],[1.0, 1.0],[1.25, 1.25]' \
  --grid 'robot.payload.mass=0.05,0.1,0.2' --out "$out/sweep"
