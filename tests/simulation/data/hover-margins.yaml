# A hover at (1, 1, 1) m for 6 s with a 1 cm offset in x, y, z: the linearized loops of
# scripts/linear_margins.py, flown (tests/simulation/test_linear_margins.py).
name: hover-margins
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 6.0
  cost: min_jerk
  spline: {intervals: 1, order: 8, smoothness: 7}
  collocation: {points: 10, nodes: chebyshev_gauss_lobatto}
  start: {position: [1, 1, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [1, 1, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0], max: [2, 2, 2]}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 100}
track:
  controllers: [fb]
  plant:
    initial_offset: {position: [0.01, 0.01, 0.01]}
  integrator: {output_rate: 100, control_rate: 2000}
