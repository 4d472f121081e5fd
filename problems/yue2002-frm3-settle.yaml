# The flagship arm with the question a vibration-control engineer asks: over the seed's 2.0 s,
# move from the seed's start to its goal (the redundancy free) so that the arm is quiet after
# arrival — a residual vibration limit that holds for payloads from 0.08 to 0.12 kg (±20 %) —
# and shakes as little as possible on the way. The plan is a clamped quintic B-spline per joint
# (10 control points, rest to rest built in), solved by SLSQP with exact gradients; every
# payload variant is simulated at every evaluation (in parallel threads) and must meet the limit,
# and the objective is the worst variant's peak deflection in motion (the epigraph bound is
# shared by the variants: the min-max plan).
#
# The arm, start, goal and limits are the seed's (problems/yue2002-frm3.yaml, a documented
# reconstruction of Yue et al. 2002: see docs/yue2002-frm3.md).

name: yue2002-frm3-settle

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

# Endpoint goal as in the seed; the final posture's redundancy is left to the optimizer.
goal:
  position: [-0.30, 0.50]    # m
  redundancy: free
  elbow: up

# One clamped B-spline per joint over the seed's 2.0 s: degree 5, 10 control points (the first
# and last three fixed by rest to rest: 4 free points per joint).
trajectory:
  form: bspline
  degree: 5
  control_points: 10
  segment_durations: [2.0]   # s; the seed's duration
  free_durations: false

# The seed's limits, plus the practitioner's: at most 0.06 mm of tip vibration in the second
# after arrival, on every payload variant (a ZVD-shaped quintic of the same 2.0 s, designed on
# the nominal model, leaves up to 0.062 mm over the same payload range).
limits:
  q: [-pi, pi]               # rad
  qd: [-8, 8]                # rad/s
  qdd: [-40, 40]             # rad/s^2
  tau: [3.5, 2.5, 1.0]       # N m
  residual: 6.0e-5           # m, peak tip deflection in [T, T + settle_time], every variant

objective:
  type: peak_tip_deflection
  window: [0, 2]             # s; during the motion
  settle_time: 1             # s; simulated after arrival for limits.residual

simulation:
  rtol: 1.0e-5
  atol: 1.0e-7
  max_steps: 200000
  output_dt: 0.001           # s
  constraint_dt: 0.01        # s
  gradient: sensitivity
  residual_window: 1         # s; reported residual, the same second as the limit

# The payloads the plan must be robust to (kg): the nominal 0.10 and ±20 %, every 0.01 kg (the
# residual is not monotone in the payload: between sparser variants it can rise again).
robustness:
  vary: {robot.payload.mass: [0.08, 0.09, 0.10, 0.11, 0.12]}
  combine: worst

optimizer:
  name: nlopt:LD_SLSQP
  seed: 1
  max_violation: 1.0e-6
  options:
    maxeval: 100             # SLSQP iterations (each simulates the five variants with sensitivities)
