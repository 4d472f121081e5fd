# flexplan plots; `gnuplot plots.gp` in this folder redraws them all,
# `gnuplot -e "figure='joint1'" plots.gp` one of them (as <name>.png.tmp).
if (!exists("figure")) figure = "all"
if (figure eq "all" || figure eq "joint1") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,800 font "sans,10"
  set output "joint1.png.tmp"
  set multiplot layout 3,1 title "Joint 1"
  set grid
  unset xlabel
  set ylabel "q1 [rad]"
  plot "trajectory.csv" skip 1 using 1:14 with lines lw 2 lc rgb "#1f77b4" title "q1", 0.55 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.75 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd1 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:20 with lines lw 2 lc rgb "#1f77b4" title "qd1"
  set xlabel "t [s]"
  set ylabel "tau1 [N m]"
  plot "trajectory.csv" skip 1 using 1:38 with lines lw 2 lc rgb "#1f77b4" title "tau1", -1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint2") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,800 font "sans,10"
  set output "joint2.png.tmp"
  set multiplot layout 3,1 title "Joint 2"
  set grid
  unset xlabel
  set ylabel "q2 [rad]"
  plot "trajectory.csv" skip 1 using 1:15 with lines lw 2 lc rgb "#1f77b4" title "q2", 0.55 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.75 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd2 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:21 with lines lw 2 lc rgb "#1f77b4" title "qd2"
  set xlabel "t [s]"
  set ylabel "tau2 [N m]"
  plot "trajectory.csv" skip 1 using 1:39 with lines lw 2 lc rgb "#1f77b4" title "tau2", -1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint3") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,800 font "sans,10"
  set output "joint3.png.tmp"
  set multiplot layout 3,1 title "Joint 3"
  set grid
  unset xlabel
  set ylabel "q3 [rad]"
  plot "trajectory.csv" skip 1 using 1:16 with lines lw 2 lc rgb "#1f77b4" title "q3", 0.55 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.75 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd3 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:22 with lines lw 2 lc rgb "#1f77b4" title "qd3"
  set xlabel "t [s]"
  set ylabel "tau3 [N m]"
  plot "trajectory.csv" skip 1 using 1:40 with lines lw 2 lc rgb "#1f77b4" title "tau3", -1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint4") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,800 font "sans,10"
  set output "joint4.png.tmp"
  set multiplot layout 3,1 title "Joint 4"
  set grid
  unset xlabel
  set ylabel "q4 [rad]"
  plot "trajectory.csv" skip 1 using 1:17 with lines lw 2 lc rgb "#1f77b4" title "q4", 0.55 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.75 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd4 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:23 with lines lw 2 lc rgb "#1f77b4" title "qd4"
  set xlabel "t [s]"
  set ylabel "tau4 [N m]"
  plot "trajectory.csv" skip 1 using 1:41 with lines lw 2 lc rgb "#1f77b4" title "tau4", -1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint5") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,800 font "sans,10"
  set output "joint5.png.tmp"
  set multiplot layout 3,1 title "Joint 5"
  set grid
  unset xlabel
  set ylabel "q5 [rad]"
  plot "trajectory.csv" skip 1 using 1:18 with lines lw 2 lc rgb "#1f77b4" title "q5", 0.55 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.75 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd5 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:24 with lines lw 2 lc rgb "#1f77b4" title "qd5"
  set xlabel "t [s]"
  set ylabel "tau5 [N m]"
  plot "trajectory.csv" skip 1 using 1:42 with lines lw 2 lc rgb "#1f77b4" title "tau5", -1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint6") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,800 font "sans,10"
  set output "joint6.png.tmp"
  set multiplot layout 3,1 title "Joint 6"
  set grid
  unset xlabel
  set ylabel "q6 [rad]"
  plot "trajectory.csv" skip 1 using 1:19 with lines lw 2 lc rgb "#1f77b4" title "q6", 0.55 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.75 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qd6 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:25 with lines lw 2 lc rgb "#1f77b4" title "qd6"
  set xlabel "t [s]"
  set ylabel "tau6 [N m]"
  plot "trajectory.csv" skip 1 using 1:43 with lines lw 2 lc rgb "#1f77b4" title "tau6", -1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 1000 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "frames") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,700 font "sans,10"
  set output "frames.png.tmp"
  set datafile separator whitespace
  set view equal xyz
  set view 60, 30
  set xyplane at 0
  set grid
  set key outside right top
  set xlabel "x [m]"
  set ylabel "y [m]"
  set zlabel "z [m]"
  set title "Robot at several instants"
  splot "frames.dat" index 0 with lines lw 2 lc rgb "#440154" title "t = 0 s", "frames.dat" index 1 with lines lw 2 lc rgb "#363b6a" title "t = 0.21 s", "frames.dat" index 2 with lines lw 2 lc rgb "#287481" title "t = 0.415 s", "frames.dat" index 3 with lines lw 2 lc rgb "#4da277" title "t = 0.625 s", "frames.dat" index 4 with lines lw 2 lc rgb "#a5c54e" title "t = 0.83 s", "frames.dat" index 5 with lines lw 2 lc rgb "#fde725" title "t = 1.04 s", "targets.dat" using 1:2:3 with points pt 7 ps 1.5 lc rgb "#d62728" title "target"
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
  set xlabel "iteration"
  plot "history.csv" skip 1 using 1:2 with linespoints pt 7 ps 0.5 lw 2 title "objective", "history.csv" skip 1 using 1:3 axes x1y2 with lines dt 2 lw 1.5 title "violation"
  set xlabel "evaluations"
  plot "history.csv" skip 1 using 4:2 with linespoints pt 7 ps 0.5 lw 2 title "objective", "history.csv" skip 1 using 4:3 axes x1y2 with lines dt 2 lw 1.5 title "violation"
  unset multiplot
  unset output
}
