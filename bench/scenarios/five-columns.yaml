# Planning benchmark (bench/, not a shipped scenario): a 6-interval minimum-snap flight at 1.5 m
# through five columns standing across the straight line, with four extra starts that detour
# around them (multi-start). Used by docs/performance.md ("Multi-start") to compare Ipopt and
# NLopt and to measure abandoned starts.
name: five-columns
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 10.0
  cost: min_snap
  spline: {intervals: 6, order: 8, smoothness: 5}
  collocation: {points: 60, nodes: uniform}
  start: {position: [0.5, 3, 1.5], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [13.5, 3.2, 1.5], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0.5], max: [14, 6, 4]}
    attitude_deg: {min: [-35, -35], max: [35, 35]}
    thrust: {min: 0.5, max: 10.0}
  obstacles:
    - {name: "column 1", center: [2.5, 3.1, 5], semi_axes: [0.4, 0.4, 5], exponents: [2, 2, 10]}
    - {name: "column 2", center: [5.0, 2.8, 5], semi_axes: [0.5, 0.5, 5], exponents: [2, 2, 10]}
    - {name: "column 3", center: [7.2, 3.3, 5], semi_axes: [0.45, 0.45, 5], exponents: [2, 2, 10]}
    - {name: "column 4", center: [9.4, 2.9, 5], semi_axes: [0.5, 0.5, 5], exponents: [2, 2, 10]}
    - {name: "column 5", center: [11.6, 3.2, 5], semi_axes: [0.4, 0.4, 5], exponents: [2, 2, 10]}
  safety_margin: {value: 0.2, kind: distance}
  screening: {obstacle_distance: 1.0, lift: true}
  initial_guess: {multi_start: 4}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 1000}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
