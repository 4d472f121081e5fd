#!/usr/bin/env bash
# Regenerates results/<problem>/<optimizer>/ : the named problems solved by each optimizer with the
# budgets quoted on the robot kinds' pages in docs/ (run after scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
fp=./build/flexplan
out=results/yue2002-frm3
$fp solve yue2002-frm3 --quiet --out $out/nlopt_LD_SLSQP
$fp solve yue2002-frm3 --quiet --optimizer ipopt \
  --set 'optimizer.options={max_iter: 25, obj_scaling_factor: 100.0}' --out $out/ipopt
# The same two gradient solvers with finite-difference gradients, for the comparison in
# docs/planar_flexible_chain.md.
$fp solve yue2002-frm3 --quiet --set simulation.gradient=finite_difference --set objective.form=direct \
  --out $out/nlopt_LD_SLSQP_fd
$fp solve yue2002-frm3 --quiet --optimizer ipopt --set simulation.gradient=finite_difference \
  --set 'optimizer.options={max_iter: 25, fd_step: 1.0e-3, fd_threads: 2, obj_scaling_factor: 100.0}' \
  --out $out/ipopt_fd
$fp solve yue2002-frm3 --quiet --optimizer nlopt:LN_COBYLA --set 'optimizer.options={maxeval: 300}' \
  --out $out/nlopt_LN_COBYLA
$fp solve yue2002-frm3 --quiet --optimizer ga \
  --set 'optimizer.options={population: 24, generations: 25, threads: 2}' --out $out/ga

# The differential-drive parking case, one run folder per optimizer.
$fp solve diffdrive-parking --quiet --out results/diffdrive-parking/ipopt
$fp solve diffdrive-parking --quiet --optimizer nlopt:LD_SLSQP --out results/diffdrive-parking/nlopt_LD_SLSQP
$fp solve diffdrive-parking --quiet --optimizer ga \
  --set 'optimizer.options={population: 40, generations: 60, mutation: gaussian, gaussian_sigma: 0.002}' \
  --out results/diffdrive-parking/ga

# The PUMA-like serial chain: min ∫τᵀτ dt around a sphere, one run folder per optimizer.
out=results/puma-point-to-point
$fp solve puma-point-to-point --quiet --out $out/nlopt_LD_SLSQP
$fp solve puma-point-to-point --quiet --optimizer ipopt --set 'optimizer.options={max_iter: 200}' --out $out/ipopt
$fp solve puma-point-to-point --quiet --optimizer nlopt:LN_COBYLA --set 'optimizer.options={maxeval: 2000}' \
  --out $out/nlopt_LN_COBYLA
$fp solve puma-point-to-point --quiet --optimizer ga \
  --set 'optimizer.options={population: 40, generations: 200, threads: 2}' --out $out/ga

# The reconstructed PaLiDA hexapod: the benchmark circle (minimum time) and a point-to-point move
# (minimum peak actuator force), one run folder per optimizer.
out=results/palida-circle
$fp solve palida-circle --quiet --out $out/nlopt_LD_SLSQP
$fp solve palida-circle --quiet --optimizer ipopt --set 'optimizer.options={max_iter: 100}' --out $out/ipopt
$fp solve palida-circle --quiet --optimizer ga \
  --set 'optimizer.options={population: 24, generations: 30, threads: 2}' --out $out/ga
out=results/palida-point-to-point
$fp solve palida-point-to-point --quiet --out $out/nlopt_LD_SLSQP
$fp solve palida-point-to-point --quiet --optimizer ipopt --set 'optimizer.options={max_iter: 60}' --out $out/ipopt
$fp solve palida-point-to-point --quiet --optimizer ga \
  --set 'optimizer.options={population: 24, generations: 20, threads: 2}' --out $out/ga
