# flexplan baselines: gnuplot baselines.gp redraws baselines.png
if (!exists("figure")) figure = "all"
if (figure eq "all" || figure eq "baselines") {
  reset
  set terminal pngcairo noenhanced size 1100,600 font "sans,10"
  set output "baselines.png.tmp"
  set grid
  set xlabel "t [s]"
  set ylabel "tip deflection [mm]"
  set title "Baselines: yue2002-frm3"
  set key outside right top
  set object 1 rect from 2, graph 0 to 3, graph 1 behind fc rgb "#e8e8e8" fs solid 1.0 noborder
  plot "baselines.dat" index 0 using 1:2 with lines lw 2 title "quintic", "baselines.dat" index 2 using 1:2 with lines lw 2 title "ZV@mid", "baselines.dat" index 5 using 1:2 with lines lw 2 title "ZVD@mid", "baselines.dat" index 8 using 1:2 with lines lw 2 title "ZVDD@mid", "baselines.dat" index 11 using 1:2 with lines lw 2 title "EI@mid", "baselines.dat" index 13 using 1:2 with lines lw 2 title "plan (solve)"
  unset output
}
