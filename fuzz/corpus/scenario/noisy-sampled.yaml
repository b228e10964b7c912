name: noisy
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
track:
  controllers: [fb, ff, rfb, rff]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity}
  plant:
    arm_length_error: 0.3
    disturbances: {x: "0.2*cos(2*t)+0.1", y: "0.1*sin(3*t)", z: "0.05", theta: "0", phi: "0"}
    noise: {position: 0.001, velocity: 0.002, attitude_deg: 0.05, rates_deg: 0.1, seed: 7}
    initial_offset: {position: [0.05, -0.05, 0.02]}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: 500}
