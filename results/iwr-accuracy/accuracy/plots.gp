# Accuracy study plots (flexplan accuracy); reads samples.csv.
if (!exists("figure")) figure = "all"
if (figure eq "all" || figure eq "carriage_position") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "carriage_position.png.tmp"
  set datafile separator ','
  set key autotitle columnhead
  set grid
  set title 'carriage position error per workspace pose (first order, robot.errors)'
  set xlabel 'pose'
  set ylabel 'mm'
  plot 'samples.csv' using 1:(1000*$12) with linespoints pt 7 ps 0.4 title 'x', 'samples.csv' using 1:(1000*$13) with linespoints pt 7 ps 0.4 title 'y', 'samples.csv' using 1:(1000*$14) with linespoints pt 7 ps 0.4 title 'z'
  unset output
}
if (figure eq "all" || figure eq "carriage_orientation") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "carriage_orientation.png.tmp"
  set datafile separator ','
  set key autotitle columnhead
  set grid
  set title 'carriage orientation error per workspace pose (first order, robot.errors)'
  set xlabel 'pose'
  set ylabel 'mrad'
  plot 'samples.csv' using 1:(1000*$15) with linespoints pt 7 ps 0.4 title 'rx', 'samples.csv' using 1:(1000*$16) with linespoints pt 7 ps 0.4 title 'ry', 'samples.csv' using 1:(1000*$17) with linespoints pt 7 ps 0.4 title 'rz'
  unset output
}
if (figure eq "all" || figure eq "hexapod_position") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "hexapod_position.png.tmp"
  set datafile separator ','
  set key autotitle columnhead
  set grid
  set title 'hexapod position error per workspace pose (first order, robot.errors)'
  set xlabel 'pose'
  set ylabel 'mm'
  plot 'samples.csv' using 1:(1000*$18) with linespoints pt 7 ps 0.4 title 'x', 'samples.csv' using 1:(1000*$19) with linespoints pt 7 ps 0.4 title 'y', 'samples.csv' using 1:(1000*$20) with linespoints pt 7 ps 0.4 title 'z'
  unset output
}
if (figure eq "all" || figure eq "hexapod_orientation") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "hexapod_orientation.png.tmp"
  set datafile separator ','
  set key autotitle columnhead
  set grid
  set title 'hexapod orientation error per workspace pose (first order, robot.errors)'
  set xlabel 'pose'
  set ylabel 'mrad'
  plot 'samples.csv' using 1:(1000*$21) with linespoints pt 7 ps 0.4 title 'rx', 'samples.csv' using 1:(1000*$22) with linespoints pt 7 ps 0.4 title 'ry', 'samples.csv' using 1:(1000*$23) with linespoints pt 7 ps 0.4 title 'rz'
  unset output
}
if (figure eq "all" || figure eq "tool_position") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "tool_position.png.tmp"
  set datafile separator ','
  set key autotitle columnhead
  set grid
  set title 'tool position error per workspace pose (first order, robot.errors)'
  set xlabel 'pose'
  set ylabel 'mm'
  plot 'samples.csv' using 1:(1000*$24) with linespoints pt 7 ps 0.4 title 'x', 'samples.csv' using 1:(1000*$25) with linespoints pt 7 ps 0.4 title 'y', 'samples.csv' using 1:(1000*$26) with linespoints pt 7 ps 0.4 title 'z'
  unset output
}
if (figure eq "all" || figure eq "tool_orientation") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "tool_orientation.png.tmp"
  set datafile separator ','
  set key autotitle columnhead
  set grid
  set title 'tool orientation error per workspace pose (first order, robot.errors)'
  set xlabel 'pose'
  set ylabel 'mrad'
  plot 'samples.csv' using 1:(1000*$27) with linespoints pt 7 ps 0.4 title 'rx', 'samples.csv' using 1:(1000*$28) with linespoints pt 7 ps 0.4 title 'ry', 'samples.csv' using 1:(1000*$29) with linespoints pt 7 ps 0.4 title 'rz'
  unset output
}
if (figure eq "all" || figure eq "comparison_position") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "comparison_position.png.tmp"
  set datafile separator ','
  set grid
  set title 'absolute position error (standard deviation, error_magnitudes)'
  set xlabel 'pose'
  set ylabel 'mm'
  plot 'samples.csv' using 1:(1000*sqrt($48**2+$49**2+$50**2)) with linespoints pt 7 ps 0.4 title 'carriage_at_tool', 'samples.csv' using 1:(1000*sqrt($42**2+$43**2+$44**2)) with linespoints pt 7 ps 0.4 title 'hexapod', 'samples.csv' using 1:(1000*sqrt($54**2+$55**2+$56**2)) with linespoints pt 7 ps 0.4 title 'tool'
  unset output
}
if (figure eq "all" || figure eq "comparison_orientation") {
  reset
  set terminal pngcairo noenhanced size 900,600 font "sans,10"
  set output "comparison_orientation.png.tmp"
  set datafile separator ','
  set grid
  set title 'absolute orientation error (standard deviation, error_magnitudes)'
  set xlabel 'pose'
  set ylabel 'mrad'
  plot 'samples.csv' using 1:(1000*sqrt($51**2+$52**2+$53**2)) with linespoints pt 7 ps 0.4 title 'carriage_at_tool', 'samples.csv' using 1:(1000*sqrt($45**2+$46**2+$47**2)) with linespoints pt 7 ps 0.4 title 'hexapod', 'samples.csv' using 1:(1000*sqrt($57**2+$58**2+$59**2)) with linespoints pt 7 ps 0.4 title 'tool'
  unset output
}
