# Nominal tracking: the six controllers on the nominal plant (no arm-length error, no
# disturbance, no noise, no initial error), where each must reproduce the reference to the
# integrator's tolerance. The plan is a short obstacle-free minimum-snap hop, quick to solve.
name: nominal-tracking
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 4.0
  cost: min_snap
  spline: {intervals: 4, order: 8, smoothness: 5}
  collocation: {points: 30, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [3, 2, 2], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [-1, -1, 0], max: [5, 5, 4]}
    attitude_deg: {min: [-30, -30], max: [30, 30]}
  solver: {name: ipopt, tolerance: 1.0e-9, max_iterations: 200}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
track:
  controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity, form: per_axis, saturation: smooth}
  plant:
    arm_length_error: 0.0
    disturbances: {x: "0", y: "0", z: "0", theta: "0", phi: "0"}
  integrator: {rtol: 1.0e-10, atol: 1.0e-12, output_rate: 100, control_rate: continuous}
