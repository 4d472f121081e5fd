# A PUMA-560-like 6-DOF arm moved point to point, with as little actuator effort as possible:
# joint-space quartic/quintic through one via point, minimize the integral of tau^T tau under joint,
# velocity, acceleration and torque limits, with the tool point kept clear of one sphere.
#
# Geometry (standard DH) and link mass properties: the PUMA 560 of Armstrong, Khatib and Burdick
# (1986) as widely tabulated (link 1 only has its rotor-side inertia about z, 0.35 kg m^2). Joint
# limits and peak torques follow the same tabulation; velocity and acceleration limits and the
# viscous friction are assumed (typical of the class, not from a data sheet).
#
# Key reference: docs/problem-files.md (robot.type serial_chain). Change any value with --set,
# e.g. --set 'environment.obstacles[0].radius=0.12' or --set optimizer.name=ga.

name: puma-point-to-point

robot:
  type: serial_chain
  convention: standard
  gravity: [0, 0, -9.81]
  joints:
    - {type: revolute, a: 0, alpha: pi/2, d: 0, theta: 0, mass: 0, com: [0, 0, 0],
       inertia: [0, 0.35, 0, 0, 0, 0], friction: {viscous: 0.5, coulomb: 0}}
    - {type: revolute, a: 0.4318, alpha: 0, d: 0, theta: 0, mass: 17.4, com: [-0.3638, 0.006, 0.2275],
       inertia: [0.13, 0.524, 0.539, 0, 0, 0], friction: {viscous: 0.5, coulomb: 0}}
    - {type: revolute, a: 0.0203, alpha: -pi/2, d: 0.15005, theta: 0, mass: 4.8, com: [-0.0203, -0.0141, 0.070],
       inertia: [0.066, 0.086, 0.0125, 0, 0, 0], friction: {viscous: 0.5, coulomb: 0}}
    - {type: revolute, a: 0, alpha: pi/2, d: 0.4318, theta: 0, mass: 0.82, com: [0, 0.019, 0],
       inertia: [1.8e-3, 1.3e-3, 1.8e-3, 0, 0, 0], friction: {viscous: 0.05, coulomb: 0}}
    - {type: revolute, a: 0, alpha: -pi/2, d: 0, theta: 0, mass: 0.34, com: [0, 0, 0],
       inertia: [0.3e-3, 0.4e-3, 0.3e-3, 0, 0, 0], friction: {viscous: 0.05, coulomb: 0}}
    - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0, mass: 0.09, com: [0, 0, 0.032],
       inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0], friction: {viscous: 0.05, coulomb: 0}}
  tool: {position: [0, 0, 0.1]}   # m, 10 cm beyond the flange along z6

start:
  q: [0, 0.5, -0.8, 0, 0.5, 0]    # rad, at rest

goal:
  q: [1.2, 0.9, -1.6, 0.5, -0.4, 0.8]   # rad, at rest

environment:
  obstacles:
    - {shape: sphere, center: [0.55, 0.30, 0.78], radius: 0.10}   # m, across the straight joint-space path
  clearance: 0.02                 # m kept between the tool point and the sphere

trajectory:
  form: quartic_quintic
  via_points: 1
  segment_durations: [1.0, 1.0]   # s
  free_durations: false

limits:
  q: [[-2.79, 2.79], [-0.785, 3.93], [-3.93, 0.785], [-1.92, 2.97], [-1.75, 1.75], [-4.64, 4.64]]
  qd: [[-2.5, 2.5], [-2.5, 2.5], [-2.5, 2.5], [-4, 4], [-4, 4], [-4, 4]]
  qdd: [[-12, 12], [-12, 12], [-12, 12], [-25, 25], [-25, 25], [-25, 25]]
  tau: [97.6, 186.4, 89.4, 24.2, 20.1, 21.3]   # N m, peak

objective:
  type: energy                    # integral of tau^T tau dt, N^2 m^2 s
  scale: 1.0e-3                   # the solvers see ~O(1) values

simulation:
  rtol: 1.0e-8                    # the forward-dynamics replay of the computed torques (record)
  atol: 1.0e-10
  output_dt: 0.01                 # s: samples of tau, energy and the tool point
  constraint_dt: 0.01             # s: torque and clearance checks
  gradient: sensitivity           # exact: the trajectory's parameter derivatives through the RNEA derivatives

optimizer:
  name: nlopt:LD_SLSQP
  seed: 1
  max_violation: 1.0e-6
  options:
    maxeval: 200
    fd_step: 1.0e-6               # used with simulation.gradient: finite_difference only
