# flexplan compare plots; `gnuplot compare.gp` in this folder redraws them all,
# `gnuplot -e "figure='compare_profile'" compare.gp` one of them (as <name>.png.tmp).
if (!exists("figure")) figure = "all"
if (figure eq "all" || figure eq "compare_convergence_evaluations") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "compare_convergence_evaluations.png.tmp"
  set grid
  set logscale x
  set key outside bottom center horizontal
  set xlabel "model evaluations"
  set ylabel "best feasible objective so far"
  set title "Convergence: median over all runs (line; none while half have no feasible point),\nmin-max over the runs with a feasible point (band)"
  plot "compare_convergence_evaluations.dat" index 0 using 1:3:4 with filledcurves fc rgb "#1f77b4" fs transparent solid 0.18 noborder notitle, "compare_convergence_evaluations.dat" index 0 using 1:2 with lines lw 2 lc rgb "#1f77b4" title "ipopt (2 of 2 runs feasible)", "compare_convergence_evaluations.dat" index 1 using 1:3:4 with filledcurves fc rgb "#d62728" fs transparent solid 0.18 noborder notitle, "compare_convergence_evaluations.dat" index 1 using 1:2 with lines lw 2 lc rgb "#d62728" title "nlopt:LD_SLSQP (2 of 2 runs feasible)", "compare_convergence_evaluations.dat" index 2 using 1:3:4 with filledcurves fc rgb "#2ca02c" fs transparent solid 0.18 noborder notitle, "compare_convergence_evaluations.dat" index 2 using 1:2 with lines lw 2 lc rgb "#2ca02c" title "nlopt:LN_COBYLA (2 of 2 runs feasible)", "compare_convergence_evaluations.dat" index 3 using 1:3:4 with filledcurves fc rgb "#ff7f0e" fs transparent solid 0.18 noborder notitle, "compare_convergence_evaluations.dat" index 3 using 1:2 with lines lw 2 lc rgb "#ff7f0e" title "ga (2 of 2 runs feasible)"
  unset output
}
if (figure eq "all" || figure eq "compare_convergence_time") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "compare_convergence_time.png.tmp"
  set grid
  set logscale x
  set key outside bottom center horizontal
  set xlabel "wall time [s]"
  set ylabel "best feasible objective so far"
  set title "Convergence: median over all runs (line; none while half have no feasible point),\nmin-max over the runs with a feasible point (band)"
  plot "compare_convergence_time.dat" index 0 using 1:3:4 with filledcurves fc rgb "#1f77b4" fs transparent solid 0.18 noborder notitle, "compare_convergence_time.dat" index 0 using 1:2 with lines lw 2 lc rgb "#1f77b4" title "ipopt (2 of 2 runs feasible)", "compare_convergence_time.dat" index 1 using 1:3:4 with filledcurves fc rgb "#d62728" fs transparent solid 0.18 noborder notitle, "compare_convergence_time.dat" index 1 using 1:2 with lines lw 2 lc rgb "#d62728" title "nlopt:LD_SLSQP (2 of 2 runs feasible)", "compare_convergence_time.dat" index 2 using 1:3:4 with filledcurves fc rgb "#2ca02c" fs transparent solid 0.18 noborder notitle, "compare_convergence_time.dat" index 2 using 1:2 with lines lw 2 lc rgb "#2ca02c" title "nlopt:LN_COBYLA (2 of 2 runs feasible)", "compare_convergence_time.dat" index 3 using 1:3:4 with filledcurves fc rgb "#ff7f0e" fs transparent solid 0.18 noborder notitle, "compare_convergence_time.dat" index 3 using 1:2 with lines lw 2 lc rgb "#ff7f0e" title "ga (2 of 2 runs feasible)"
  unset output
}
if (figure eq "all" || figure eq "compare_profile") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "compare_profile.png.tmp"
  set grid
  set logscale x 2
  set key outside bottom center horizontal
  set xrange [1:2]
  set yrange [0:1.05]
  set xlabel "performance ratio tau (evaluations to target / fewest of all optimizers)"
  set ylabel "share of the 2 runs with ratio <= tau"
  set title "Performance profile (target: feasible and within 1 % of the best known objective)"
  plot "compare_profile.dat" index 0 using 1:2 with lines lw 2 dt 1 lc rgb "#1f77b4" title "ipopt", "compare_profile.dat" index 1 using 1:2 with lines lw 2 dt 2 lc rgb "#d62728" title "nlopt:LD_SLSQP", "compare_profile.dat" index 2 using 1:2 with lines lw 2 dt 3 lc rgb "#2ca02c" title "nlopt:LN_COBYLA", "compare_profile.dat" index 3 using 1:2 with lines lw 2 dt 4 lc rgb "#ff7f0e" title "ga"
  unset output
}
