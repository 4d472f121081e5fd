# flexplan baselines: gnuplot baselines.gp redraws baselines.png
if (!exists("figure")) figure = "all"
if (figure eq "all" || figure eq "baselines") {
  reset
  set terminal pngcairo noenhanced size 1100,600 font "sans,10"
  set output "baselines.png.tmp"
  set grid
  set xlabel "t [s]"
  set ylabel "tip deflection [mm]"
  set title "Baselines: yue2002-frm3-settle"
  set key outside right top
  set object 1 rect from 2, graph 0 to 3, graph 1 behind fc rgb "#e8e8e8" fs solid 1.0 noborder
  plot "baselines.dat" index 0 using 1:2 with lines lw 2 title "quintic", "baselines.dat" index 13 using 1:2 with lines lw 2 title "ZV@equal", "baselines.dat" index 14 using 1:2 with lines lw 2 title "ZVD@equal", "baselines.dat" index 15 using 1:2 with lines lw 2 title "ZVDD@equal", "baselines.dat" index 16 using 1:2 with lines lw 2 title "EI@equal", "baselines.dat" index 21 using 1:2 with lines lw 2 title "plan (solve)"
  unset output
}
