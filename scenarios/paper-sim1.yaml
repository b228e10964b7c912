# The paper's Simulation 1 (Abadi et al. 2019, Sec. 7.1), exactly as printed.
#
# Planning: the AR-Drone from rest at (0, 0, 0) to rest at (5, 11, 0) in 5 s, minimum jerk (21)
# (read as the third derivative, ERRATA item 26), boxes (100)-(104), the three blocks (105)-(107)
# and three cylinders (108)-(110), and R = 0.1 as the level-set offset of (20), (111)-(116). One
# B-spline interval of order 12 and smoothness 11 (36 variables), 25 Chebyshev-Gauss-Lobatto
# points.
#
# Note: the vehicle flies at z = 0, where the z-term ((z - 5)/5)^10 of every obstacle equals 1.
# Their cross-section there is tiny: the cylinders' ((x-2)/0.9)^2 + ((y-3)/0.9)^2 >= 0.1 is a
# radius of 0.285 m instead of 0.9 m, and the blocks shrink likewise. This reproduces the paper
# faithfully; scenarios/full-size-obstacles.yaml flies at z = 5 where they have their full size.
#
# The attitude bounds of +-90 deg cannot bind (atan2 never reaches them); the planner always
# imposes g + z'' >= plan.bounds.min_lift_acceleration (thrust pointing up) instead.
#
# Tracking: the paper's RFB and RFF experiment (alpha = 0.4, d_x = d_y = d_z = cos(2t) + 1,
# d_theta = d_phi = 0, epsilon = 0.1, Q = I, the printed gains). The paper never gives beta
# (ERRATA item 22); beta = 1 here, written explicitly. The true arm length is 40 % longer than
# the nominal one the controllers know (arm_length_error = alpha). FB and FF run too, for
# comparison, and FB and FF with the disturbance observer (fb_dob, ff_dob, track.observer at its
# defaults; docs/controllers.md). As the paper, the vehicle is at rest and level at t = 0 while
# the disturbance already pushes it with 4 m/s^2: scenarios/paper-sim1-hover.yaml is the same
# flight after a hover in the same disturbance.
# ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
name: paper-simulation-1
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 5.0
  cost: min_jerk
  spline: {intervals: 1, order: 12, smoothness: 11}
  collocation: {points: 25, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [5, 11, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0], max: [10, 15, 10]}      # (100)-(102)
    attitude_deg: {min: [-90, -90], max: [90, 90]}     # (103)-(104), [pitch theta, roll phi]
  obstacles:
    - {name: "block 1 (105)", center: [2, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "block 2 (106)", center: [8, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "block 3 (107)", center: [7, 3, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "cylinder 1 (108)", center: [2, 3, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
    - {name: "cylinder 2 (109)", center: [5, 9, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
    - {name: "cylinder 3 (110)", center: [3, 10, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
  safety_margin: {value: 0.1, kind: level_set}        # R = 0.1 of (111)-(116)
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 500}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
track:
  controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}   # K11..K14, K21..K24, K31, K32
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity, form: per_axis, saturation: boundary_layer}
  plant:
    arm_length_error: 0.4
    disturbances: {x: "cos(2*t)+1", y: "cos(2*t)+1", z: "cos(2*t)+1", theta: "0", phi: "0"}
    noise: {position: 0.0, velocity: 0.0, attitude: 0.0, rates: 0.0, seed: 1}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: continuous}
