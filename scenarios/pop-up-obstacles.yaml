# Pop-up obstacles (docs/replanning.md): three pillars near the straight path of a
# Simulation-1-like flight, each unknown to the planner until the reference comes within 2 m of
# its surface (track.replan.sensing_radius). The vehicle flies (0, 0, 1) -> (5, 11, 1) in 5 s,
# minimum jerk; the first plan is the straight line (nothing is known at t0). Three B-spline
# intervals of order 10: with the jet fixed to snap at the splice and the goal fixed, one interval
# of order 12 leaves three free control points per axis, too stiff to swerve around a pillar seen
# 2 m ahead (every replan is then rejected and the flight collides; docs/replanning.md). flatquad-track replans at 20 Hz (NLopt, warm-started, 5 ms assumed latency);
# a replan that still passes the dense check against what is known keeps the plan, so solves
# happen when a pillar appears. summary.json reports when each pillar was seen and the flown
# path's clearance to all three.
name: pop-up-obstacles
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 5.0
  cost: min_jerk
  spline: {intervals: 3, order: 10, smoothness: 7}
  collocation: {points: 41, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [5, 11, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [-2, -2, 0], max: [10, 15, 5]}
  obstacles:
    - {name: pillar 1, center: [1.43, 2.67, 1], semi_axes: [0.4, 0.4, 3], exponents: [2, 2, 10]}
    - {name: pillar 2, center: [2.27, 5.60, 1], semi_axes: [0.4, 0.4, 3], exponents: [2, 2, 10]}
    - {name: pillar 3, center: [3.89, 8.19, 1], semi_axes: [0.4, 0.4, 3], exponents: [2, 2, 10]}
  safety_margin: {value: 0.2, kind: distance}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 500}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
  screening: {obstacle_distance: 1.0, lift: true}   # the replans solve small NLPs (docs/replanning.md)
track:
  controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.1, beta: 1.0, epsilon: 0.1, Q: identity, form: per_axis, saturation: boundary_layer}
  plant:
    arm_length_error: 0.1
    disturbances: {x: "0.1*cos(2*t)", y: "0.1*sin(2*t)", z: "0", theta: "0", phi: "0"}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: 500}
  replan: {rate: 20, solver: nlopt, sensing_radius: 2.0, latency: 0.005}
