#!/usr/bin/env bash
# The H4 redundant-sensor accuracy study: Monte Carlo real robots over the 625-pose grid, usual vs
# redundant joint control. Writes results/h4-accuracy/{table.md, table.csv, samples.csv,
# summary.json} and the plots theta_error.png, xyz_error.png (gnuplot).
# Usage: scripts/h4-accuracy.sh [build dir] [extra flexplan accuracy options, e.g. --robots 5]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
out=results/h4-accuracy
"$build/flexplan" accuracy problems/h4-accuracy.yaml --grid --out "$out" "$@"

# Robot 0 (the first Monte Carlo draw): the errors at every pose, usual vs redundant.
gnuplot <<GP
set datafile separator ','
set terminal pngcairo size 1000,420
set output '$out/theta_error.png'
set title 'H4, robot 0: static theta error over the 625 poses'
set xlabel 'pose index'
set ylabel 'theta error [deg]'
set key outside
plot '$out/samples.csv' every ::1 using (\$1==0 ? \$2 : 1/0):10 with points pt 7 ps 0.4 title 'usual', \
     '' every ::1 using (\$1==0 ? \$2 : 1/0):14 with points pt 7 ps 0.4 title 'redundant'
set terminal pngcairo size 1000,900
set output '$out/xyz_error.png'
set multiplot layout 3,1 title 'H4, robot 0: static position error, usual vs redundant'
do for [c=0:2] {
  set ylabel sprintf('%s error [mm]', c==0 ? 'x' : c==1 ? 'y' : 'z')
  plot '$out/samples.csv' every ::1 using (\$1==0 ? \$2 : 1/0):(column(7+c)) with points pt 7 ps 0.4 title 'usual', \
       '' every ::1 using (\$1==0 ? \$2 : 1/0):(column(11+c)) with points pt 7 ps 0.4 title 'redundant'
}
unset multiplot
GP
echo "plots written to $out"
