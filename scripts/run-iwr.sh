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
# The propagated tool-position error along the seam (optimized resolution, Ipopt).
if command -v gnuplot > /dev/null; then
  gnuplot <<'GP'
set terminal pngcairo size 900,600
set output 'results/iwr-seam/ipopt/seam_error.png'
set datafile separator ','
set grid
set title 'IWR seam: propagated tool-position error (standard deviation), Ipopt resolution'
set xlabel 't [s]'
set ylabel 'mm'
plot 'results/iwr-seam/ipopt/trajectory.csv' using 1:(1000*$15) skip 1 with lines title 'sigma x', \
     '' using 1:(1000*$16) skip 1 with lines title 'sigma y', \
     '' using 1:(1000*$17) skip 1 with lines title 'sigma z'
GP
fi
echo "written: results/iwr-accuracy/, results/iwr-seam/"
