# flexplan animation: gnuplot animation.gp redraws animation.gif
set term gif animate delay 5 size 800,700 optimize
set output "animation.gif.tmp"
times = "0.000 0.050 0.100 0.150 0.200 0.250 0.300 0.350 0.400 0.450 0.500 0.550 0.600 0.650 0.700 0.750 0.800 0.850 0.900 0.950 1.000 1.050 1.100 1.150 1.200 1.250 1.300 1.350 1.400 1.450 1.500 1.550 1.600 1.650 1.700 1.750 1.800 1.850 1.900 1.950 2.000 2.050 2.100 2.150 2.200 2.250 2.300 2.350 2.400 2.450 2.500 2.550 2.600 2.650 2.700 2.750 2.800 2.850 2.900 2.950 3.000"
set grid
set key off
set xrange [-0.421397:0.479289]
set yrange [-0.196147:0.621585]
set xlabel "x [m]"
set ylabel "y [m]"
set size ratio -1
do for [i = 0:60] {
  set title sprintf("%s  t = %s s", "yue2002-frm3, deflection x50", word(times, i + 1))
  plot "animation.dat" index i with lines lw 3 lc rgb "#1f77b4", "targets.dat" using 1:2 with points pt 7 ps 1.5 lc rgb "#d62728" title "target"
}
unset output
