# A short scenario for the campaign tests: 1.5 s from rest to rest past one post, tracked with
# sampled control at 200 Hz so that a run takes a few milliseconds.
name: campaign-short
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 1.5
  cost: min_jerk
  spline: {intervals: 1, order: 8, smoothness: 7}
  collocation: {points: 12, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [2, 1, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [-1, -1, 0], max: [3, 2, 3]}
  obstacles:
    - {name: "post", center: [1.0, 0.2, 1.5], semi_axes: [0.2, 0.2, 2], exponents: [2, 2, 10]}
  safety_margin: {value: 0.05, kind: distance}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 300}
  verify: {points_per_interval: 20, refine: true, on_violation: fail}
track:
  controllers: [fb, rff]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.2, beta: 0.5, epsilon: 0.1, Q: identity}
  plant:
    arm_length_error: 0.1
    disturbances: {x: "0.1*cos(2*t)", y: "0.1", z: "0", theta: "0", phi: "0"}
  integrator: {rtol: 1.0e-7, atol: 1.0e-9, output_rate: 50, control_rate: 200}
