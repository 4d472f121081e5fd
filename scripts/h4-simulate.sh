#!/usr/bin/env bash
# The H4's 0.2 s move (0, 0, -500 mm, 0) -> (100, -100, -400 mm, 0.2 rad) under PD joint control,
# rigid plant, three cases: no geometric errors, errors (usual loop), errors + redundant theta
# sensor. `flexplan simulate` writes the run folder (trajectory.csv with the closed-loop errors
# <case>_ex .. <case>_etheta, the 3-D robot drawings); this script adds the error plots.
# Usage: scripts/h4-simulate.sh [build dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=results/h4-accuracy/simulate
"$build/flexplan" simulate problems/h4-accuracy.yaml --out "$out"

gnuplot <<GP
set datafile separator ','
set key autotitle columnhead
set terminal pngcairo size 1000,900
do for [c in "ideal errors redundant"] {
  set output sprintf('$out/closed_loop_%s.png', c)
  set multiplot layout 2,1 title sprintf('H4 0.2 s move under PD joint control: %s', c)
  set xlabel 't [s]'
  set ylabel 'position error [mm]'
  plot '$out/trajectory.csv' using 1:(1000*column(c.'_ex')) with lines title 'x', \
       '' using 1:(1000*column(c.'_ey')) with lines title 'y', \
       '' using 1:(1000*column(c.'_ez')) with lines title 'z'
  set ylabel 'theta error [deg]'
  plot '$out/trajectory.csv' using 1:(180/pi*column(c.'_etheta')) with lines title 'theta'
  unset multiplot
}
GP
echo "plots written to $out"
