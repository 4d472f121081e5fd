# The PaLiDA Gough-Stewart hexapod moved from pose to pose through one via pose (position and
# orientation of the platform, with their rates, are decision variables), minimizing the peak
# actuator force max_{t,j} |Q_j(t)| under the strokes, the cardan-angle limits, |Q_j| <= 1 kN,
# |v| <= 1 m/s and a bound on cond(J^-1). The forces come from the 19-body inverse dynamics with
# dry + viscous friction on the struts and dry friction on the cardan angles.
#
# RECONSTRUCTION, not published data: geometry, bodies, friction and limits are the project's
# documented reconstruction of a generic 6-6 hexapod (see palida-circle.yaml and
# docs/gough_stewart.md); the two poses are our choice.
#
# Key reference: docs/problem-files.md (robot.type gough_stewart).

name: palida-point-to-point

robot:
  type: gough_stewart
  gravity: [0, 0, -9.81]
  base:
    radius: 0.40
    angles: [-pi/12, pi/12, 7*pi/12, 3*pi/4, 5*pi/4, 17*pi/12]
  platform:
    radius: 0.20
    angles: [-pi/4, pi/4, 5*pi/12, 11*pi/12, 13*pi/12, 19*pi/12]
    mass: 4.0
    com: [0, 0, 0]
    inertia: [0.04, 0.04, 0.08]
  leg_frames: radial
  ring: {mass: 0.5, inertia: [0.002, 0.002]}
  stator: {mass: 6.0, com: 0.15, inertia: [0.04, 0.005]}
  slider: {mass: 1.5, com: 0.20, inertia: [0.02, 0.001]}
  friction: {length_dry: 20, length_viscous: 60, alpha_dry: 0.5, beta_dry: 0.5}
  coulomb_smoothing: 1.0e-3
  cardan_limit: 7*pi/36
  max_platform_speed: 1.0
  max_condition: 20

start:
  pose: [-0.06, 0.04, 0.58, 0, 0, 0]     # m, rad; at rest

goal:
  pose: [0.07, -0.05, 0.64, 0.2, -0.1, 0.1]   # at rest

trajectory:
  form: task_space
  via_points: 1
  segment_durations: [0.4, 0.4]          # s
  free_durations: false

limits:
  q: [[0.55, 0.75], [0.55, 0.75], [0.55, 0.75], [0.55, 0.75], [0.55, 0.75], [0.55, 0.75]]
  tau: [1000, 1000, 1000, 1000, 1000, 1000]

objective:
  type: peak_torque                      # peak actuator force, N
  scale: 1.0e-2

simulation:
  rtol: 1.0e-8
  atol: 1.0e-10
  output_dt: 0.005
  constraint_dt: 0.005
  gradient: finite_difference

optimizer:
  name: nlopt:LD_SLSQP
  seed: 1
  max_violation: 1.0e-6
  options:
    maxeval: 200
    fd_step: 1.0e-6
