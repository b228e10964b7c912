# The paper's room flown at mid-height, z = 5 m, where the z-term ((z - 5)/5)^10 of the obstacles
# (105)-(110) vanishes and they have their full size: blocks of 4 m x 2 m, cylinders of radius
# 0.9 m. (At the paper's z = 0 they shrink to almost nothing; see paper-sim1.yaml.)
#
# The way from (0, 0, 5) to (5, 11, 5) threads the 2 m gap between blocks 1 and 2 (x in [4, 6])
# and passes cylinder 2 at (5, 9). The margin is a distance (0.3 m added to every semi-axis: the
# vehicle's radius plus clearance), which is what a user means by a safety margin. A single
# degree-11 polynomial cannot bend that sharply, so the flat outputs are splines of 6 intervals;
# the waypoints give the initial guess its homotopy class, and two multi-start detours look for a
# better one. Thrust, attitude and rates are bounded as a real AR-Drone would need.
name: full-size-obstacles
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 8.0
  cost: min_snap
  spline: {intervals: 6, order: 8, smoothness: 5}
  collocation: {points: 80, nodes: chebyshev_gauss_lobatto}
  start: {position: [0.5, 0.5, 5], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [5, 11, 5], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0], max: [10, 15, 10]}
    attitude_deg: {min: [-35, -35], max: [35, 35]}
    rates_deg: {min: [-180, -180], max: [180, 180]}
    thrust: {min: 0.5, max: 10.0}
  obstacles:
    - {name: "block 1 (105)", center: [2, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "block 2 (106)", center: [8, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "block 3 (107)", center: [7, 3, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "cylinder 1 (108)", center: [2, 3, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
    - {name: "cylinder 2 (109)", center: [5, 9, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
    - {name: "cylinder 3 (110)", center: [3, 10, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
  safety_margin: {value: 0.3, kind: distance}
  initial_guess:
    waypoints: [[4.2, 4.6, 5], [5, 7, 5], [6.5, 9, 5]]
    multi_start: 2
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 1000}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
track:
  controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity}
  plant:
    arm_length_error: 0.2
    disturbances: {x: "0.2*sin(t)", y: "0.2*cos(0.7*t)", z: "0", theta: "0", phi: "0"}
    noise: {position: 0.001, velocity: 0.01, attitude_deg: 0.1, rates_deg: 0.5, seed: 7}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: 500}
