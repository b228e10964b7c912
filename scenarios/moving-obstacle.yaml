# A moving obstacle crosses the straight path of a Simulation-1-like flight at mid-course
# (docs/replanning.md). The vehicle flies (0, 0, 1) -> (5, 11, 1) in 5 s, minimum jerk, one
# B-spline interval of order 12. A cylinder of radius 0.5 m (a person, say) walks across the
# straight line at 0.8 m/s and curves: its centre is at the line's midpoint at t = 2.5 s,
#   c(t) = (2.5, 5.5, 1) + 0.8 n (t - 2.5) + 0.1 d (t - 2.5)^2,
# n = (0.9104, -0.4139) across the line, d = (0.4139, 0.9104) along it.
#
# The planner knows where the obstacle is and how fast it moves at each replan, and predicts it
# at constant velocity from there: the first plan's prediction puts it 0.625 m off at mid-course.
# flatquad-track replans at 20 Hz (NLopt, warm-started, 5 ms assumed latency) and tracks the
# spliced reference with every controller; summary.json reports the flown path's clearance to
# the obstacle where it truly is, and the plan made once at t0 for the obstacle where it starts
# ("replan.frozen_plan", which collides).
name: moving-obstacle
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 5.0
  cost: min_jerk
  spline: {intervals: 1, order: 12, smoothness: 11}
  collocation: {points: 25, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [5, 11, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [-2, -2, 0], max: [10, 15, 5]}
  obstacles:
    - name: walker
      center: [2.5, 5.5, 1]
      semi_axes: [0.5, 0.5, 3]
      exponents: [2, 2, 10]
      motion:
        path: {x: "0.7283*(t-2.5) + 0.04139*(t-2.5)^2", y: "-0.3311*(t-2.5) + 0.09104*(t-2.5)^2"}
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
  replan: {rate: 20, solver: nlopt, latency: 0.005}
