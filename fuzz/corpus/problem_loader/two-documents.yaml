# The flagship case: a three-link planar flexible redundant manipulator moved from rest to rest
# with as little tip vibration as possible.
#
# Paper: Yue, Henrich, Xu, Tso, IASTED MIC 2002.
#
# RECONSTRUCTED VALUES. Our copy of the paper lost many of its digits. Every value below
# is either kept from the paper where the number survived, or reconstructed so that it agrees with
# the digits that did survive and gives plausible dynamics (small deformations, torque limits
# that can become active within the acceleration limits). The reasoning behind each choice is in
# docs/yue2002-frm3.md; the comment on each value says where it comes
# from. Treat results from this file as results for this reconstruction, not as the paper's.
#
# Key reference: docs/problem-files.md. Change any value from the command line with --set,
# e.g. --set robot.links[0].elements=8.

name: yue2002-frm3

robot:
  type: planar_flexible_chain
  gravity: [0, 0]            # paper: the arm moves in a horizontal plane
  damping: {alpha: 0, beta: 0}   # the paper states none; kept here so sweeps can vary it

  # Rotor inertia of each joint's drive, kg m^2. Lost in the paper: reconstructed, decreasing
  # towards the tip like the drives they belong to.
  joints:
    - {hub_inertia: 2.0e-3}  # joint 1, reconstructed
    - {hub_inertia: 1.0e-3}  # joint 2, reconstructed
    - {hub_inertia: 0.5e-3}  # joint 3, reconstructed

  # Three identical aluminium strips. The paper's cross-section is "width ?4 mm" (read as 4 mm,
  # the bending thickness in the plane of motion) by "height ? mm" (lost; 12 mm chosen), so
  # A = 4.8e-5 m^2 and I = 12e-3 * (4e-3)^3 / 12 = 6.4e-11 m^4.
  links:
    - length: 0.25           # m; paper "?50 mm", reconstructed as 250 mm
      elements: 4            # not in the paper; project default, sweepable
      youngs_modulus: 7.1e10 # Pa; aluminium, as in the paper
      shear_modulus: 2.7e10  # Pa; aluminium, recorded only (Euler-Bernoulli beams ignore it)
      density: 2700          # kg/m^3; aluminium, as in the paper
      section: {in_plane: 0.004, out_of_plane: 0.012}  # m; see the note above
      tip_mass: 0.14         # kg; the next joint's drive, paper "?40 g", reconstructed as 140 g
      tip_inertia: 0         # kg m^2; not in the paper, the drive is taken as a point mass
    - length: 0.25           # as link 1
      elements: 4
      youngs_modulus: 7.1e10
      shear_modulus: 2.7e10
      density: 2700
      section: {in_plane: 0.004, out_of_plane: 0.012}
      tip_mass: 0.14         # kg; drive of joint 3, as for link 1
      tip_inertia: 0
    - length: 0.25           # as link 1
      elements: 4
      youngs_modulus: 7.1e10
      shear_modulus: 2.7e10
      density: 2700
      section: {in_plane: 0.004, out_of_plane: 0.012}
      tip_mass: 0            # no drive at the end of the last link; the payload is below
      tip_inertia: 0

  payload: {mass: 0.10, inertia: 0}  # kg at the endpoint; paper "?0 g", reconstructed as 100 g

# Start posture, at rest, as in docs/yue2002-frm3.md; the endpoint is near (0.373, 0.510) m.
start:
  q: [0.2, 0.8, 0.6]         # rad

# Endpoint goal, at rest, reached right to left as in the paper's example. The final posture has
# one redundant degree of freedom, left to the optimizer. The elbow keeps the start's branch
# (q2 = 0.8 >= 0 is "up").
goal:
  position: [-0.30, 0.50]    # m; as in docs/yue2002-frm3.md
  redundancy: free           # paper: chosen by the optimizer
  elbow: up                  # same branch as the start posture

# Paper: one via point; quartic start->via, quintic via->goal, 1 s each, durations fixed.
trajectory:
  form: quartic_quintic
  via_points: 1
  segment_durations: [1.0, 1.0]  # s
  free_durations: false
  duration_bounds: [0.2, 5.0]    # s; project default, used only with free_durations: true

# Limits on every joint (paper), torques from the full flexible inverse dynamics.
limits:
  q: [-pi, pi]               # rad; paper
  qd: [-8, 8]                # rad/s; paper
  qdd: [-40, 40]             # rad/s^2; paper
  tau: [3.5, 2.5, 1.0]       # N m, |tau_i| <= tau[i]; paper "?.5, ?.5, ?.0", digits reconstructed

# The paper's objective: the largest endpoint deflection (deformed vs rigid arm at the same joint
# angles) during the 2 s motion.
objective:
  type: peak_tip_deflection
  window: [0, 2]             # s; the whole motion
  settle_time: 0             # s; nothing simulated after arrival

# Not in the paper: project settings, written out so the file alone fixes the results.
# CVODES BDF2 (A-stable on the undamped element modes). Measured on this arm against a
# 1e-9 reference: rtol 1e-5 / atol 1e-7 gives the peak tip deflection to 2e-4 relative in
# ~2 100 steps; rtol 1e-6 / atol 1e-9 to 1e-5 in ~8 300 steps (4x the cost).
simulation:
  rtol: 1.0e-5
  atol: 1.0e-7
  max_steps: 200000
  output_dt: 0.001           # s
  constraint_dt: 0.01        # s; torque limits are checked on this grid
  gradient: sensitivity      # exact gradients: CVODES forward sensitivities (docs/planar_flexible_chain.md)

# The paper used a genetic algorithm (--optimizer ga). The default here is SLSQP with exact
# gradients (simulation.gradient: sensitivity) on the epigraph form of the peak objective
# (objective.form: auto). fd_step/fd_threads apply only with gradient: finite_difference:
# fd_step 1e-3 (relative) sits above the integrator's noise (~1e-5 relative), where the default
# cbrt(eps) step would differentiate that noise.
# Options belong to the optimizer named here; `flexplan solve --optimizer OTHER` starts OTHER
# from its own defaults unless options are given with --set optimizer.options={...}.
optimizer:
  name: nlopt:LD_SLSQP
  seed: 1
  max_violation: 1.0e-6
  options:
    maxeval: 40              # SLSQP iterations (each costs one simulation with sensitivities)
    fd_step: 1.0e-3
    fd_threads: 2

---
name: second
