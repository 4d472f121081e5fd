# The IWR intersector welding robot along a weld seam: accuracy-aware redundancy resolution.
# The carriage's four joints are a spline through 5 knots along the seam (the decision
# variables); the hexapod legs follow by inverse kinematics; the objective is the propagated
# tool-pose error (mean trace of the covariance, orientation counted over a 0.5 m lever) plus a
# little carriage motion, under leg strokes, leg-angle and cond(J1) limits. The record compares
# the result with the naive resolutions "carriage follows, hexapod centred" (the start) and
# "carriage parked, hexapod does everything".
#
# RECONSTRUCTION, not published data: the paper's DH table lost its signs and its dimensions,
# error magnitudes and input ranges lost digits. The values below are the project's
# reconstruction of them: the carriage DH table (standard DH, every twist +pi/2, which reproduces
# the paper's forward and inverse kinematics term by term), a1 = 0.9 m, a2 = 0, a3 = 0.22 m,
# a4 = 0.5 m; hexapod base joints on a 0.28 m circle and platform joints on a 0.15 m circle
# (pairs 30 degrees apart), home platform 0.5 m above the base, Z-Y-X Euler angles; error
# magnitudes 0.1 mm on leg lengths, joint coordinates, a and d, 0.01 degree on theta and alpha;
# carriage ranges 0 < d1 < 0.8 m, 0 < d2 < 0.5 m, 0 < theta3 < 180 deg, 20 < theta4 < 90 deg.
# Leg strokes, joint-angle limits, the platform pose boxes and the seam are assumed (the seam is
# shorter than a vessel sector's ~2 m: the reconstructed d1 range is 0.8 m).
#
# Key reference: docs/problem-files.md (robot.type hybrid_serial_parallel).

name: iwr-seam

robot:
  type: hybrid_serial_parallel
  carriage:
    type: serial_chain
    convention: standard
    joints:
      - {type: prismatic, a: 0.9, alpha: pi/2, d: 0, theta: 0}      # d1
      - {type: prismatic, a: 0, alpha: pi/2, d: 0, theta: pi/2}     # d2
      - {type: revolute, a: 0.22, alpha: pi/2, d: 0, theta: 0}      # theta3
      - {type: revolute, a: 0.5, alpha: pi/2, d: 0, theta: 0}       # theta4
  hexapod:
    base: {radius: 0.28, angles: [-pi/12, pi/12, 7*pi/12, 3*pi/4, 5*pi/4, 17*pi/12]}
    platform: {radius: 0.15, angles: [-pi/4, pi/4, 5*pi/12, 11*pi/12, 13*pi/12, 19*pi/12]}
    home: [0, 0, 0.5, 0, 0, 0]     # m, rad: platform in the carriage end frame
    cardan_limit: 0.61             # rad (35 deg), leg to base normal
    spherical_limit: 0.79          # rad (45 deg), leg to platform normal
    max_condition: 50
  tool: {position: [0, 0, 0]}      # m, tool point at the platform origin
  errors:                          # the "real" robot of the first-order report (m, rad)
    carriage:
      theta: [1.7453292519943295e-4, 1.7453292519943295e-4, 1.7453292519943295e-4, 1.7453292519943295e-4]
      d: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
      a: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
      alpha: [1.7453292519943295e-4, 1.7453292519943295e-4, 1.7453292519943295e-4, 1.7453292519943295e-4]
    hexapod:
      legs: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
      base_points: 1.0e-4
      platform_points: 1.0e-4
  error_magnitudes:                # standard deviations of the covariance propagation (m, rad)
    carriage: {theta: 1.7453292519943295e-4, d: 1.0e-4, a: 1.0e-4, alpha: 1.7453292519943295e-4}
    hexapod: {legs: 1.0e-4, base_points: 1.0e-4, platform_points: 1.0e-4}
  accuracy:
    samples: 200
    seed: 1
    robots: 50                     # Monte Carlo real robots per pose and error scale
    platform_position: [[-0.05, 0.05], [-0.05, 0.05], [0.45, 0.55]]   # m, carriage frame
    platform_angles: [[-0.15, 0.15], [-0.15, 0.15], [-0.15, 0.15]]    # rad, alpha, beta, gamma
  redundancy: {orientation_lever: 0.5, motion_weight: 0.1, knots: 5}
  seam:                            # up a wall facing +y, then an arc towards -x
    start: [1.4, -0.92, 0.1]
    direction: [0, 0, 1]
    wall_normal: [0, 1, 0]
    straight_length: 0.45
    arc_radius: 0.3
    arc_angle: -0.25
    work_angle: 0.1
    speed: 0.01
    samples: 21

start:
  q: [0.1, 0.2, pi/2, pi/2, 0.5274, 0.5274, 0.5274, 0.5274, 0.5274, 0.5274]   # m, rad

limits:
  q: [[0, 0.8], [0, 0.5], [0, pi], [pi/9, pi/2],
      [0.42, 0.64], [0.42, 0.64], [0.42, 0.64], [0.42, 0.64], [0.42, 0.64], [0.42, 0.64]]

objective:
  type: pose_error

optimizer:
  name: ipopt
  options: {max_iter: 100}
