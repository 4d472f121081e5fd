# flexplan plots; `gnuplot plots.gp` in this folder redraws them all,
# `gnuplot -e "figure='joint1'" plots.gp` one of them (as <name>.png.tmp).
if (!exists("figure")) figure = "all"
if (figure eq "all" || figure eq "joint1") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,1050 font "sans,10"
  set output "joint1.png.tmp"
  set multiplot layout 4,1 title "Joint 1"
  set grid
  unset xlabel
  set ylabel "q1 [rad]"
  plot "trajectory.csv" skip 1 using 1:2 with lines lw 2 lc rgb "#1f77b4" title "q1", -3.141592654 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 3.141592654 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd1 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:5 with lines lw 2 lc rgb "#1f77b4" title "qd1", -8 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 8 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qdd1 [rad/s^2]"
  plot "trajectory.csv" skip 1 using 1:8 with lines lw 2 lc rgb "#1f77b4" title "qdd1", -40 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 40 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set xlabel "t [s]"
  set ylabel "tau1 [N m]"
  plot "trajectory.csv" skip 1 using 1:11 with lines lw 2 lc rgb "#1f77b4" title "tau1", -3.5 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 3.5 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint2") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,1050 font "sans,10"
  set output "joint2.png.tmp"
  set multiplot layout 4,1 title "Joint 2"
  set grid
  unset xlabel
  set ylabel "q2 [rad]"
  plot "trajectory.csv" skip 1 using 1:3 with lines lw 2 lc rgb "#1f77b4" title "q2", -3.141592654 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 3.141592654 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd2 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:6 with lines lw 2 lc rgb "#1f77b4" title "qd2", -8 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 8 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qdd2 [rad/s^2]"
  plot "trajectory.csv" skip 1 using 1:9 with lines lw 2 lc rgb "#1f77b4" title "qdd2", -40 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 40 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set xlabel "t [s]"
  set ylabel "tau2 [N m]"
  plot "trajectory.csv" skip 1 using 1:12 with lines lw 2 lc rgb "#1f77b4" title "tau2", -2.5 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 2.5 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint3") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,1050 font "sans,10"
  set output "joint3.png.tmp"
  set multiplot layout 4,1 title "Joint 3"
  set grid
  unset xlabel
  set ylabel "q3 [rad]"
  plot "trajectory.csv" skip 1 using 1:4 with lines lw 2 lc rgb "#1f77b4" title "q3", -3.141592654 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 3.141592654 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd3 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:7 with lines lw 2 lc rgb "#1f77b4" title "qd3", -8 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 8 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qdd3 [rad/s^2]"
  plot "trajectory.csv" skip 1 using 1:10 with lines lw 2 lc rgb "#1f77b4" title "qdd3", -40 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 40 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set xlabel "t [s]"
  set ylabel "tau3 [N m]"
  plot "trajectory.csv" skip 1 using 1:13 with lines lw 2 lc rgb "#1f77b4" title "tau3", -1 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 1 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "tip_deflection") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,500 font "sans,10"
  set output "tip_deflection.png.tmp"
  set grid
  set xlabel "t [s]"
  set ylabel "tip deflection [mm]"
  set title "Tip deflection"
  set object 1 rect from 2, graph 0 to 3, graph 1 behind fc rgb "#e8e8e8" fs solid 1.0 noborder
  set label 1 "settling window" at 2, graph 0.95 offset 0.5, 0 tc rgb "#606060"
  plot "trajectory.csv" skip 1 using 1:(1e3*column(14)) with lines lw 2 title "tip_dx", "trajectory.csv" skip 1 using 1:(1e3*column(15)) with lines lw 2 title "tip_dy", "trajectory.csv" skip 1 using 1:(1e3*column(16)) with lines lw 2 title "tip_deflection"
  unset output
}
if (figure eq "all" || figure eq "frames") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,700 font "sans,10"
  set output "frames.png.tmp"
  set datafile separator whitespace
  set size ratio -1
  set grid
  set key outside right top
  set xlabel "x [m]"
  set ylabel "y [m]"
  set title "Robot at several instants"
  plot "frames.dat" index 0 with lines lw 2 lc rgb "#440154" title "t = 0 s", "frames.dat" index 1 with lines lw 2 lc rgb "#3b2562" title "t = 0.25 s", "frames.dat" index 2 with lines lw 2 lc rgb "#334970" title "t = 0.5 s", "frames.dat" index 3 with lines lw 2 lc rgb "#2a6d7e" title "t = 0.75 s", "frames.dat" index 4 with lines lw 2 lc rgb "#21918c" title "t = 1 s", "frames.dat" index 5 with lines lw 2 lc rgb "#58a772" title "t = 1.25 s", "frames.dat" index 6 with lines lw 2 lc rgb "#8fbc59" title "t = 1.5 s", "frames.dat" index 7 with lines lw 2 lc rgb "#c6d23f" title "t = 1.75 s", "frames.dat" index 8 with lines lw 2 lc rgb "#fde725" title "t = 2 s", "targets.dat" using 1:2 with points pt 7 ps 1.5 lc rgb "#d62728" title "target"
  unset output
}
if (figure eq "all" || figure eq "convergence") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,800 font "sans,10"
  set output "convergence.png.tmp"
  set multiplot layout 2,1 title "Convergence"
  set grid
  set ylabel "objective"
  set y2label "violation"
  set ytics nomirror
  set y2tics
  set logscale y
  set logscale y2
  set xlabel "iteration"
  plot "history.csv" skip 1 using 1:2 with linespoints pt 7 ps 0.5 lw 2 title "objective", "history.csv" skip 1 using 1:3 axes x1y2 with lines dt 2 lw 1.5 title "violation"
  set xlabel "evaluations"
  plot "history.csv" skip 1 using 4:2 with linespoints pt 7 ps 0.5 lw 2 title "objective", "history.csv" skip 1 using 4:3 axes x1y2 with lines dt 2 lw 1.5 title "violation"
  unset multiplot
  unset output
}
