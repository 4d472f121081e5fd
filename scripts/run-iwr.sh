#!/usr/bin/env bash
# The IWR hybrid robot (problems/iwr-accuracy.yaml, problems/iwr-seam.yaml): the accuracy study
# over random workspace poses (samples, summary, plots in results/iwr-accuracy/accuracy/), the
# first-order errors at the start configuration, and the accuracy-aware redundancy resolution
# along the weld seam by each optimizer (run folders in results/iwr-seam/<optimizer>/).
# Extra arguments go to the accuracy study (e.g. --samples 50).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FLEXPLAN_BUILD_DIR:-build}"
[[ -f "$build/CMakeCache.txt" ]] || ./scripts/build.sh
cmake --build "$build" --target flexplan -j2
fp="$build/flexplan"
mkdir -p results/iwr-accuracy
"$fp" accuracy iwr-accuracy --out results/iwr-accuracy/accuracy "$@" | tee results/iwr-accuracy/accuracy.txt
"$fp" accuracy iwr-accuracy --q 0.2,0.2,1.5707963267948966,1.5707963267948966,0.52740,0.52740,0.52740,0.52740,0.52740,0.52740 \
  --json > results/iwr-accuracy/start-errors.json
"$fp" solve iwr-accuracy --quiet --out results/iwr-accuracy/ipopt || true
for optimizer in ipopt nlopt:LN_COBYLA ga; do
  "$fp" solve iwr-seam --optimizer "$optimizer" --quiet --out "results/iwr-seam/${optimizer//:/_}" || true
done
# The propagated tool-position error along the seam: each optimizer's resolution against the two
# naive ones ("carriage follows, hexapod centred" and "carriage parked, hexapod does everything").
if command -v gnuplot > /dev/null; then
  for run in results/iwr-seam/*/; do
    gnuplot <<GP
set terminal pngcairo size 900,600
set output '${run}seam_error.png'
set datafile separator ','
set key autotitle columnhead left top opaque box
set grid
set title 'IWR seam: propagated tool-position error sqrt(tr Sigma_P), $(basename "$run") vs the naive resolutions'
set xlabel 't [s]'
set ylabel 'mm'
plot '${run}trajectory.csv' using 1:(1000*column('sigma_p')) with lines lw 2 title 'optimized', \
     '' using 1:(1000*column('follows_sigma_p')) with lines title 'carriage follows, hexapod centred', \
     '' using 1:(1000*column('parked_sigma_p')) with lines title 'carriage parked, hexapod does everything', \
     '' using 1:(1000*column('sigma_x')) with lines dt 2 title 'optimized: sigma x', \
     '' using 1:(1000*column('sigma_y')) with lines dt 2 title 'optimized: sigma y', \
     '' using 1:(1000*column('sigma_z')) with lines dt 2 title 'optimized: sigma z'
GP
  done
fi
echo "written: results/iwr-accuracy/, results/iwr-seam/"
