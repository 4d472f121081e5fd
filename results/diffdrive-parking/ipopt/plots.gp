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
  plot "trajectory.csv" skip 1 using 1:2 with lines lw 2 lc rgb "#1f77b4" title "q1"
  set ylabel "qd1 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:4 with lines lw 2 lc rgb "#1f77b4" title "qd1", -6.67 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 6.67 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qdd1 [rad/s^2]"
  plot "trajectory.csv" skip 1 using 1:6 with lines lw 2 lc rgb "#1f77b4" title "qdd1"
  set xlabel "t [s]"
  set ylabel "tau1 [N m]"
  plot "trajectory.csv" skip 1 using 1:8 with lines lw 2 lc rgb "#1f77b4" title "tau1", -0.06 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.06 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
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
  plot "trajectory.csv" skip 1 using 1:3 with lines lw 2 lc rgb "#1f77b4" title "q2"
  set ylabel "qd2 [rad/s]"
  plot "trajectory.csv" skip 1 using 1:5 with lines lw 2 lc rgb "#1f77b4" title "qd2", -6.67 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 6.67 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  set ylabel "qdd2 [rad/s^2]"
  plot "trajectory.csv" skip 1 using 1:7 with lines lw 2 lc rgb "#1f77b4" title "qdd2"
  set xlabel "t [s]"
  set ylabel "tau2 [N m]"
  plot "trajectory.csv" skip 1 using 1:9 with lines lw 2 lc rgb "#1f77b4" title "tau2", -0.06 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.06 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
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
  plot "frames.dat" index 0 with lines lw 2 lc rgb "#440154" title "t = 0 s", "frames.dat" index 1 with lines lw 2 lc rgb "#383167" title "t = 3.34 s", "frames.dat" index 2 with lines lw 2 lc rgb "#2d6179" title "t = 6.68 s", "frames.dat" index 3 with lines lw 2 lc rgb "#21918c" title "t = 10 s", "frames.dat" index 4 with lines lw 2 lc rgb "#6aae6a" title "t = 13.3 s", "frames.dat" index 5 with lines lw 2 lc rgb "#b4ca47" title "t = 16.7 s", "frames.dat" index 6 with lines lw 2 lc rgb "#fde725" title "t = 20 s", "obstacles.dat" using 1:2:3 with circles fs transparent solid 0.3 border lc rgb "#7f7f7f" title "obstacle", "targets.dat" using 1:2 with points pt 7 ps 1.5 lc rgb "#d62728" title "target"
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
