# The PaLiDA Gough-Stewart hexapod (six linear direct drives, 19 bodies: platform and per strut a
# cardan ring, a stator and a slider) on its benchmark circle: the platform origin runs once round
# a circle in mid-workspace whose plane is inclined 30 degrees (turned about the base x axis), at
# constant orientation. The path is fixed, the time law theta(t) is free: minimize the motion time
# subject to |Q_j| <= 1 kN, the strokes, the cardan-angle limits, |v| <= 1 m/s (the benchmark's
# peak speed) and a bound on cond(J^-1). Set objective.type: energy for the integral of
# sum Q_j^2 dt (the direct drives' copper losses) instead.
#
# RECONSTRUCTION, not published data: Abdellatif et al. give the structure but no geometry, masses,
# friction values, strokes or circle radius/centre. Geometry, bodies and friction are the
# project's documented reconstruction of a generic 6-6 hexapod (base radius 0.40 m, platform radius
# 0.20 m, leg frames Rz(phi_j) with x radial); strokes 0.55-0.75 m, cardan limit 35 deg and
# Q_max = 1 kN are reconstructed limits; the circle's radius (0.10 m) and centre are our choice.
#
# Key reference: docs/problem-files.md (robot.type gough_stewart). The actuator forces come from
# the 19-body inverse dynamics with dry + viscous friction on the struts and dry friction on the
# cardan angles (docs/gough_stewart.md).

name: palida-circle

robot:
  type: gough_stewart
  gravity: [0, 0, -9.81]
  base:                                  # A_j = 0.40 (cos phi, sin phi, 0): -15, 15, 105, 135, 225, 255 deg
    radius: 0.40
    angles: [-pi/12, pi/12, 7*pi/12, 3*pi/4, 5*pi/4, 17*pi/12]
  platform:                              # b_j = 0.20 (cos psi, sin psi, 0): -45, 45, 75, 165, 195, 285 deg
    radius: 0.20
    angles: [-pi/4, pi/4, 5*pi/12, 11*pi/12, 13*pi/12, 19*pi/12]
    mass: 4.0                            # kg, COM at the platform origin
    com: [0, 0, 0]
    inertia: [0.04, 0.04, 0.08]          # kg m^2 about the COM (our choice; not in the reconstruction)
  leg_frames: radial                     # U-joint first axis = y of Rz(phi_j)
  ring: {mass: 0.5, inertia: [0.002, 0.002]}                 # COM at A_j
  stator: {mass: 6.0, com: 0.15, inertia: [0.04, 0.005]}     # COM 0.15 m from A_j along the strut
  slider: {mass: 1.5, com: 0.20, inertia: [0.02, 0.001]}     # COM 0.20 m below B_j
  friction: {length_dry: 20, length_viscous: 60, alpha_dry: 0.5, beta_dry: 0.5}   # N, N s/m, N m, N m
  coulomb_smoothing: 1.0e-3              # m/s, rad/s: tanh(qd/eps) for the dry friction
  cardan_limit: 7*pi/36                  # rad, 35 deg on every alpha_j, beta_j
  max_platform_speed: 1.0                # m/s
  max_condition: 20                      # cond(J^-1) bound
  path:
    center: [0, 0, 0.60]                 # m, mid-workspace (the home pose's height)
    radius: 0.10                         # m
    inclination: pi/6                    # rad, 30 deg
    orientation: [0, 0, 0]

start:
  pose: [0.10, 0, 0.60, 0, 0, 0]         # the circle's start point (theta = 0), at rest

trajectory:
  form: path                             # time law theta(t) from 0 to 2 pi: quartic, quintic
  via_points: 1
  segment_durations: [0.8, 0.8]          # s
  free_durations: true
  duration_bounds: [0.3, 3.0]

limits:
  q: [[0.55, 0.75], [0.55, 0.75], [0.55, 0.75], [0.55, 0.75], [0.55, 0.75], [0.55, 0.75]]   # m, strokes
  tau: [1000, 1000, 1000, 1000, 1000, 1000]   # N, peak actuator forces

objective:
  type: duration
  scale: 1.0

simulation:
  rtol: 1.0e-8                           # the forward-dynamics replay of the planned forces
  atol: 1.0e-10
  output_dt: 0.005                       # s (the paper's controller ran at 0.5 ms; 5 ms for planning)
  constraint_dt: 0.005
  gradient: finite_difference

optimizer:
  name: nlopt:LD_SLSQP
  seed: 1
  max_violation: 1.0e-6
  options:
    maxeval: 200
    fd_step: 1.0e-6
