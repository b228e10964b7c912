# Planning benchmark (bench/, not a shipped scenario): a 4-interval minimum-jerk slalom at 2 m
# between four blocks, from a moving start (1 m/s along x) to rest, with four extra starts
# (multi-start). Used by docs/performance.md ("Multi-start" and the lever tables).
name: slalom-jerk
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 8.0
  cost: min_jerk
  spline: {intervals: 4, order: 10, smoothness: 7}
  collocation: {points: 50, nodes: chebyshev_gauss_lobatto}
  start: {position: [0.5, 2, 2], velocity: [1, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [11.5, 2.5, 2], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0.5], max: [12, 5, 4]}
    attitude_deg: {min: [-40, -40], max: [40, 40]}
  obstacles:
    - {name: "block 1", center: [3, 1.4, 5], semi_axes: [0.5, 1.2, 5], exponents: [10, 10, 10]}
    - {name: "block 2", center: [5.5, 3.4, 5], semi_axes: [0.5, 1.2, 5], exponents: [10, 10, 10]}
    - {name: "block 3", center: [8, 1.6, 5], semi_axes: [0.5, 1.2, 5], exponents: [10, 10, 10]}
    - {name: "block 4", center: [10, 3.0, 5], semi_axes: [0.4, 0.8, 5], exponents: [10, 10, 10]}
  safety_margin: {value: 0.2, kind: distance}
  initial_guess: {multi_start: 4}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 1000}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
