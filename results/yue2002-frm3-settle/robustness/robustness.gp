# flexplan robustness: gnuplot robustness.gp redraws robustness.png
if (!exists("figure")) figure = "all"
if (figure eq "all" || figure eq "robustness") {
  reset
  set terminal pngcairo noenhanced size 1000,600 font "sans,10"
  set output "robustness.png.tmp"
set title "Robustness: yue2002-frm3-settle"
set xlabel "lowest natural frequency / nominal"
set ylabel "residual vibration [mm]"
set logscale y
set key outside right
set grid
plot "robustness.dat" index 0 using 1:2 with linespoints title "plan (solve)", "robustness.dat" index 1 using 1:2 with linespoints title "quintic", "robustness.dat" index 2 using 1:2 with linespoints title "ZV@equal", "robustness.dat" index 3 using 1:2 with linespoints title "ZVD@equal", "robustness.dat" index 4 using 1:2 with linespoints title "ZVDD@equal", "robustness.dat" index 5 using 1:2 with linespoints title "EI@equal", 0.03634648518 with lines dashtype 2 lc rgb "gray40" title "5 % of the unshaped residual"
  unset output
}
