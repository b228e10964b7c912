# The paper's Simulation 1 exactly as printed (scenarios/paper-sim1.yaml: the same plan, plant,
# disturbance and start), tracked with every closed-loop pole at -12 1/s instead of the printed
# gains' -5 (K = 625, 500, 150, 20 on x and y; 25, 10 on z). As printed, the vehicle is level and
# at rest at t = 0 while d(0)/M = 4 m/s^2 already acts on each axis: the attitude cannot jump, so
# that acceleration error is real, and how much position error it leaves is set by the tracking
# error dynamics, not by the disturbance estimate (docs/reproduction.md, section 8). Faster poles
# answer it with less error and more torque; the table of section 8 shows both.
# ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
name: paper-simulation-1-fast-poles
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
  poles: {x: [-12, -12, -12, -12], y: [-12, -12, -12, -12], z: [-12, -12]}   # the paper's: all at -5
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity, form: per_axis, saturation: boundary_layer}
  plant:
    arm_length_error: 0.4
    disturbances: {x: "cos(2*t)+1", y: "cos(2*t)+1", z: "cos(2*t)+1", theta: "0", phi: "0"}
    noise: {position: 0.0, velocity: 0.0, attitude: 0.0, rates: 0.0, seed: 1}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: continuous}
