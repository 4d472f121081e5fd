#!/usr/bin/env bash
# The hexapod's computed-force control and identification study: builds bench/palida_control_study.cpp,
# runs it into results/palida-control/ (trajectory-<controller>.csv, controllers.csv, sweep.csv,
# identification.csv, summary.md) and plots with gnuplot:
#   forces.png  model forces Q1..Q4 along the 1 m/s circle, rigid-body only vs rigid + friction
#   errors.png  leg-length errors e1..e4 of joint_pd, cfc_rigid and cfc_friction
#   sweep.png   peak error vs circle speed, per controller (log scale)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FLEXPLAN_BUILD_DIR:-build}"
[[ -f "$build/CMakeCache.txt" ]] || ./scripts/build.sh
cmake -S . -B "$build" -DFLEXPLAN_BUILD_BENCHMARKS=ON > /dev/null
cmake --build "$build" --target palida_control_study -j2
out=results/palida-control
mkdir -p "$out"
"$build/bench/palida_control_study" "$out"
if command -v gnuplot > /dev/null; then
  gnuplot <<GP
set datafile separator ','
set terminal pngcairo size 1200,900
set output '$out/forces.png'
set multiplot layout 2,2 title 'Model forces along the 1 m/s circle'
do for [j=1:4] {
  set title sprintf('Q_{a%d}', j); set xlabel 't [s]'; set ylabel 'N'
  plot '$out/trajectory-cfc_friction.csv' using 1:(column(sprintf('Qrb%d', j))) with lines title 'rigid body', \
       '' using 1:(column(sprintf('Qrb%d', j)) + column(sprintf('Qf%d', j))) with lines title 'rigid body + friction'
}
unset multiplot
set output '$out/errors.png'
set multiplot layout 2,2 title 'Leg-length tracking errors'
do for [j=1:4] {
  set title sprintf('e_%d', j); set xlabel 't [s]'; set ylabel 'mm'
  plot '$out/trajectory-joint_pd.csv' using 1:(1e3*column(sprintf('e%d', j))) with lines title 'joint\_pd', \
       '$out/trajectory-cfc_rigid.csv' using 1:(1e3*column(sprintf('e%d', j))) with lines title 'cfc\_rigid', \
       '$out/trajectory-cfc_friction.csv' using 1:(1e3*column(sprintf('e%d', j))) with lines title 'cfc\_friction'
}
unset multiplot
set output '$out/sweep.png'
set title 'Peak leg-length error vs circle speed'; set xlabel 'peak speed [m/s]'; set ylabel 'peak error [mm]'
set logscale y
plot for [c in 'joint_pd cfc_rigid cfc_friction'] '$out/sweep.csv' using 1:(strcol(2) eq c ? 1e3*\$4 : NaN) with linespoints title c
GP
else
  echo "gnuplot not found: no plots" >&2
fi
echo "written: $out"
