# The H4 four-dof parallel robot (x, y, z, theta) with a redundant encoder on the nacelle's
# rotation: its static accuracy with and without the redundant sensor (`flexplan accuracy
# h4-accuracy --grid`: Monte Carlo "real" robots with geometric errors, the nominal model in the
# controller, 625 poses), and as a planning problem the 0.2 s move from (0, 0, -500 mm, 0) to
# (100, -100, -400 mm, 0.2 rad) with the lowest peak motor torque.
#
# The geometry is a RECONSTRUCTION (R-H4), not the original robot's data (its dimensions are not
# known): motors at (-0.15, 0, 0), (0.15, 0, 0), (0.05, 0.15, 0), (-0.05, 0.15, 0) m with
# alpha = (0, pi, 3pi/2, 3pi/2); arms l = 0.30 m, forearms L = 0.35 m; nacelle half spacing
# d = 0.05 m, lateral-bar offset h = 0.12 m. Masses, inertias and torque limits are assumed
# (typical of the class, not from a data sheet).
#
# Key reference: docs/problem-files.md (robot.type h4). Change any value with --set.

name: h4-accuracy

robot:
  type: h4
  gravity: [0, 0, -9.81]
  arms:
    - {motor_position: [-0.15, 0, 0], angle: 0,        arm: 0.30, forearm: 0.35, branch: 1}
    - {motor_position: [0.15, 0, 0],  angle: pi,       arm: 0.30, forearm: 0.35, branch: 1}
    - {motor_position: [0.05, 0.15, 0],  angle: 3*pi/2, arm: 0.30, forearm: 0.35, branch: 1}
    - {motor_position: [-0.05, 0.15, 0], angle: 3*pi/2, arm: 0.30, forearm: 0.35, branch: 1}
  nacelle: {half_spacing: 0.05, bar_offset: 0.12, mass: 0.8, inertia: 2.0e-3}
  arm_inertia: 0.02       # kg m^2 about the motor axis, rotor included (assumed)
  arm_mass: 0.4           # kg (assumed)
  arm_com: 0.5
  forearm_mass: 0.1       # kg per forearm, half at the elbow, half at the nacelle (assumed)
  sensor: {gear: 4, counts_per_rev: 40000}
  bounds: {det_jx: 1.0e-4, det_jq: 5.0e-5, gripper: pi}
  control: {kp: 2000, kd: 25, settle: 0.3}   # PD joint control of the closed-loop replay (assumed)
  accuracy:
    robots: 20
    seed: 1
    theta_lever: 0.1              # m: a theta error counts as 0.1 m x dtheta in the rms row
    grid: {x: [-0.1, 0.1], y: [-0.1, 0.1], z: [-0.6, -0.4], theta: [-pi/12, pi/12], steps: 5}
    errors:                       # m, uniform: the error ranges of the redundant-sensor study
      arm: [-3.0e-3, 1.0e-3]
      forearm: [-0.4e-3, 0.6e-3]
      radius: [-0.5e-3, 0.5e-3]
      spacing: [-0.1e-3, 0.1e-3]

start:
  pose: [0, 0, -0.5, 0, 0, 0]           # m, rad: x, y, z, theta, 0, 0 (at rest)

goal:
  pose: [0.1, -0.1, -0.4, 0.2, 0, 0]    # m, rad (at rest)

trajectory:
  form: task_space
  via_points: 1
  segment_durations: [0.1, 0.1]   # s: the 0.2 s move as the start
  free_durations: false

limits:
  tau: [15, 15, 15, 15]           # N m, peak motor torques (assumed)

objective:
  type: peak_torque               # max |tau_i| / tau_max,i

simulation:
  output_dt: 0.002                # s
  constraint_dt: 0.002            # s
  gradient: finite_difference

optimizer:
  name: ipopt
  seed: 1
  max_violation: 1.0e-6
  options:
    max_iter: 200
