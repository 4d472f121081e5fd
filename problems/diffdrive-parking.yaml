# A differential two-wheeled mobile robot after Kardoš 2014 (Lagrangian dynamics in the
# wheel frame) parked pose to pose, from (0, 0, 0) to (2, 1, pi/2), around
# two round obstacles placed on the straight line between start and goal.
#
# The robot is a ROBOTIS TurtleBot3 Burger (DifferentialDriveParams::turtlebot3Burger(), its values
# and sources are documented in dynamics/differential_drive/differential_drive.hpp); the limits are
# DifferentialDriveLimits::turtlebot3Burger(). Joints are the wheel angles: q1 = right, q2 = left.
#
# Key reference: docs/problem-files.md. Change any value from the command line with --set,
# e.g. --set optimizer.name=ga or --set 'environment.obstacles[0].radius=0.2'.

name: diffdrive-parking

robot:
  type: differential_drive
  body_mass: 0.943          # kg: published total ~1 kg minus two URDF wheel links of 0.0285 kg
  body_radius: 0.070        # m: cylinder with the URDF chassis yaw inertia (= half the 0.14 m footprint)
  wheel_mass: 0.0285        # kg per wheel, URDF wheel link
  wheel_radius: 0.033       # m, published
  wheel_separation: 0.160   # m, published
  viscous_friction: 5.0e-4  # N m s/rad per wheel, assumed (same order as rolling resistance at full speed)
  rolling_resistance: 3.0e-3  # N m per wheel, assumed: coefficient 0.02 x (1 kg g / 2) x r
  rolling_smoothing: 0.05   # rad/s: tanh(qd/0.05) instead of sgn(qd), for the gradient solvers
  decoupled: false          # Kardoš's coupled model (true: the decoupled one, for robust control)

start:
  q: [0, 0]                 # wheel angles, rad (any value: only changes are physical)
  pose: [0, 0, 0]           # x, y (m), heading (rad), at rest

goal:
  pose: [2.0, 1.0, pi/2]    # at rest
  tolerance: {position: 0.02, heading: 0.05}   # m, rad

environment:
  # Both centres lie on the straight line y = x / 2, so driving straight is blocked.
  obstacles:
    - {center: [0.6, 0.3], radius: 0.15}
    - {center: [1.4, 0.7], radius: 0.15}
  workspace: [-0.5, 2.5, -0.5, 1.5]   # m, a 3 m x 2 m room
  clearance: 0.02           # m, on top of the robot radius max(body_radius, wheel_separation/2) = 0.08

trajectory:
  form: quartic_quintic
  via_points: 2
  # Speed up over the first segment, cruise, slow down over the last: at 0.22 m/s the ~2.6 m path
  # needs ~12 s of cruising; 20 s leaves room for the detour and the turn into the parking pose.
  segment_durations: [4.0, 12.0, 4.0]
  free_durations: false

limits:
  qd: [-6.67, 6.67]         # rad/s: the published 0.22 m/s / 0.033 m (DiffDriveLimits.max_wheel_speed)
  # N m: DiffDriveLimits.traction_torque, mu 0.6 x 3.1 N per drive wheel x r, well below the
  # Dynamixel XL430's 0.4 N m continuous rating: the binding limit (the tyres slip above it).
  tau: [0.06, 0.06]

objective:
  type: energy              # integral of tau^T tau dt, N^2 m^2 s; about 1e-3 here, mostly the
  scale: 1000.0             # rolling and viscous loads: the solvers minimize 1000 x energy

simulation:
  rtol: 1.0e-9              # the pose is integrated by CVODES; tight, because the solvers use
  atol: 1.0e-10             # finite differences of it
  max_steps: 100000
  output_dt: 0.02           # s: trajectory.csv, energy and path length
  constraint_dt: 0.02       # s: torque, clearance and workspace checks
  gradient: finite_difference

optimizer:
  name: ipopt
  seed: 1
  max_violation: 1.0e-6
  # Our first-order check after the solve differentiates the same integrated pose: its KKT
  # residual carries that noise too (8e-3 at the optimum, the projected gradient 6e-5), so it is
  # held to Ipopt's acceptable level here.
  kkt_tolerance: 1.0e-2
  options:
    max_iter: 300
    tol: 1.0e-6
    # Finite differences of an integrated pose leave ~1e-4 of noise in the dual infeasibility:
    # accept 1e-3 once it holds for 10 iterations in a row.
    acceptable_tol: 1.0e-3
    acceptable_iter: 10
    limited_memory_max_history: 30
