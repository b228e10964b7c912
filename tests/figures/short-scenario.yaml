# A short scenario for the figure test (tests/figures): 2 s from rest to rest past one cylinder
# (the paper's exponents 2, 2, 10) and one block, with bounds on thrust, torques and body rates so
# that every panel of every figure has something to draw. Small enough to plan and track in a
# second or two.
name: figures-short
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 2.0
  cost: min_jerk
  spline: {intervals: 2, order: 8, smoothness: 5}
  collocation: {points: 20, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [3, 2, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [-1, -1, 0], max: [4, 3, 3]}
    attitude_deg: {min: [-40, -40], max: [40, 40]}
    thrust: {min: 0.5, max: 12.0}
    torques: {min: [-0.5, -0.5], max: [0.5, 0.5]}
    rates_deg: {min: [-300, -300], max: [300, 300]}
  obstacles:
    - {name: "post", center: [1.4, 1.0, 1.5], semi_axes: [0.3, 0.3, 2], exponents: [2, 2, 10]}
    - {name: "crate", center: [2.6, 0.4, 1], semi_axes: [0.3, 0.2, 1], exponents: [10, 10, 10]}
  safety_margin: {value: 0.1, kind: distance}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 300}
  verify: {points_per_interval: 50, refine: true, on_violation: fail}
track:
  controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.2, beta: 0.5, epsilon: 0.1, Q: identity, form: per_axis, saturation: boundary_layer}
  plant:
    arm_length_error: 0.2
    disturbances: {x: "0.1*cos(2*t)", y: "0.1", z: "0.05*sin(3*t)", theta: "0", phi: "0"}
  integrator: {rtol: 1.0e-7, atol: 1.0e-9, output_rate: 100, control_rate: continuous}
