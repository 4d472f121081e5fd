# flexplan plots; `gnuplot plots.gp` in this folder redraws them all,
# `gnuplot -e "figure='joint1'" plots.gp` one of them (as <name>.png.tmp).
if (!exists("figure")) figure = "all"
if (figure eq "all" || figure eq "joint1") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint1.png.tmp"
  set multiplot layout 1,1 title "Joint 1"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q1 [rad]"
  plot "trajectory.csv" skip 1 using 1:2 with lines lw 2 lc rgb "#1f77b4" title "q1", 0 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.8 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint2") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint2.png.tmp"
  set multiplot layout 1,1 title "Joint 2"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q2 [rad]"
  plot "trajectory.csv" skip 1 using 1:3 with lines lw 2 lc rgb "#1f77b4" title "q2", 0 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.5 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint3") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint3.png.tmp"
  set multiplot layout 1,1 title "Joint 3"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q3 [rad]"
  plot "trajectory.csv" skip 1 using 1:4 with lines lw 2 lc rgb "#1f77b4" title "q3", 0 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 3.141592654 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint4") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint4.png.tmp"
  set multiplot layout 1,1 title "Joint 4"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q4 [rad]"
  plot "trajectory.csv" skip 1 using 1:5 with lines lw 2 lc rgb "#1f77b4" title "q4", 0.3490658504 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 1.570796327 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint5") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint5.png.tmp"
  set multiplot layout 1,1 title "Joint 5"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q5 [rad]"
  plot "trajectory.csv" skip 1 using 1:6 with lines lw 2 lc rgb "#1f77b4" title "q5", 0.42 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.64 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint6") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint6.png.tmp"
  set multiplot layout 1,1 title "Joint 6"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q6 [rad]"
  plot "trajectory.csv" skip 1 using 1:7 with lines lw 2 lc rgb "#1f77b4" title "q6", 0.42 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.64 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint7") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint7.png.tmp"
  set multiplot layout 1,1 title "Joint 7"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q7 [rad]"
  plot "trajectory.csv" skip 1 using 1:8 with lines lw 2 lc rgb "#1f77b4" title "q7", 0.42 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.64 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint8") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint8.png.tmp"
  set multiplot layout 1,1 title "Joint 8"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q8 [rad]"
  plot "trajectory.csv" skip 1 using 1:9 with lines lw 2 lc rgb "#1f77b4" title "q8", 0.42 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.64 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint9") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint9.png.tmp"
  set multiplot layout 1,1 title "Joint 9"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q9 [rad]"
  plot "trajectory.csv" skip 1 using 1:10 with lines lw 2 lc rgb "#1f77b4" title "q9", 0.42 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.64 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
  unset multiplot
  unset output
}
if (figure eq "all" || figure eq "joint10") {
  reset
  set datafile separator ","
  set terminal pngcairo noenhanced size 900,300 font "sans,10"
  set output "joint10.png.tmp"
  set multiplot layout 1,1 title "Joint 10"
  set grid
  unset xlabel
  set xlabel "t [s]"
  set ylabel "q10 [rad]"
  plot "trajectory.csv" skip 1 using 1:11 with lines lw 2 lc rgb "#1f77b4" title "q10", 0.42 with lines dt 2 lw 1.5 lc rgb "#c0392b" title "limit", 0.64 with lines dt 2 lw 1.5 lc rgb "#c0392b" notitle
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
  splot "frames.dat" index 0 with lines lw 2 lc rgb "#440154" title "t = 0 s", "frames.dat" index 1 with lines lw 2 lc rgb "#334970" title "t = 13.1 s", "frames.dat" index 2 with lines lw 2 lc rgb "#21918c" title "t = 26.2 s", "frames.dat" index 3 with lines lw 2 lc rgb "#8fbc59" title "t = 39.4 s", "frames.dat" index 4 with lines lw 2 lc rgb "#fde725" title "t = 52.5 s", "targets.dat" using 1:2:3 with points pt 7 ps 1.5 lc rgb "#d62728" title "target"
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
