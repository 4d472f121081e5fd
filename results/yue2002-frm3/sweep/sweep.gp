# flexplan sweep plot; `gnuplot sweep.gp` in this folder redraws it
set terminal pngcairo noenhanced size 900,650 font "sans,10"
set output "sweep.png.tmp"
set title "yue2002-frm3: objective, 9 of 9 cases"
set xlabel "trajectory.segment_durations"
set ylabel "robot.payload.mass"
set cblabel "objective"
set xtics ("[0.8, 0.8]" 0, "[1.0, 1.0]" 1, "[1.25, 1.25]" 2)
set ytics ("0.05" 0, "0.1" 1, "0.2" 2)
set xrange [-0.5:2.5]
set yrange [-0.5:2.5]
set palette rgbformulae 33,13,10
set style fill solid 1.0 noborder
set style textbox opaque noborder
plot "sweep_plot.dat" using 1:2:(0.5):(0.5):($4 == 1 ? $3 : NaN) with boxxyerror lc palette notitle, "" using 1:($4 == 1 ? NaN : $2):(0.5):(0.5) with boxxyerror lc rgb "#bbbbbb" notitle, "" using 1:2:5 with labels boxed font ",10" notitle
unset output
