# A dense random forest: 41 tree trunks (vertical cylinders of radius 0.3-0.6 m, exponents
# 2, 2, 10 with a 10 m tall z-semi-axis) scattered over a 20 m x 20 m area by Poisson-disk
# sampling (seed 20260101, at least 1.6 m between trunk surfaces, 2 m clear around start and
# goal). The vehicle crosses it diagonally at about 1.5 m, where the trunks have almost their full
# radius ((1.5 - 5)/5)^10 = 0.03). Margin: 0.25 m of distance. Obstacle problems have many local
# minima, so the planner also tries 2 detours and keeps the best verified plan. With 41 obstacles
# the NLP keeps obstacle rows only near each trunk (plan.screening); the dense check adds rows
# back wherever the path cuts a trunk between them, so the plan is verified all the same.
name: random-forest
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 16.0
  cost: min_snap
  spline: {intervals: 10, order: 8, smoothness: 5}
  collocation: {points: 80, nodes: uniform}
  start: {position: [0.5, 0.5, 1.5], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [19.5, 19.5, 1.5], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0.5], max: [20, 20, 4]}
    attitude_deg: {min: [-35, -35], max: [35, 35]}
    thrust: {min: 0.5, max: 10.0}
  obstacles:
    - {name: "tree 1", center: [2.26, 6.56, 5], semi_axes: [0.3, 0.3, 5], exponents: [2, 2, 10]}
    - {name: "tree 2", center: [16.5, 17.52, 5], semi_axes: [0.42, 0.42, 5], exponents: [2, 2, 10]}
    - {name: "tree 3", center: [16.71, 4.52, 5], semi_axes: [0.45, 0.45, 5], exponents: [2, 2, 10]}
    - {name: "tree 4", center: [6.0, 15.49, 5], semi_axes: [0.55, 0.55, 5], exponents: [2, 2, 10]}
    - {name: "tree 5", center: [5.27, 7.51, 5], semi_axes: [0.46, 0.46, 5], exponents: [2, 2, 10]}
    - {name: "tree 6", center: [14.15, 12.48, 5], semi_axes: [0.5, 0.5, 5], exponents: [2, 2, 10]}
    - {name: "tree 7", center: [2.54, 13.29, 5], semi_axes: [0.49, 0.49, 5], exponents: [2, 2, 10]}
    - {name: "tree 8", center: [7.85, 18.06, 5], semi_axes: [0.56, 0.56, 5], exponents: [2, 2, 10]}
    - {name: "tree 9", center: [13.85, 9.24, 5], semi_axes: [0.32, 0.32, 5], exponents: [2, 2, 10]}
    - {name: "tree 10", center: [17.51, 13.56, 5], semi_axes: [0.53, 0.53, 5], exponents: [2, 2, 10]}
    - {name: "tree 11", center: [11.35, 18.24, 5], semi_axes: [0.52, 0.52, 5], exponents: [2, 2, 10]}
    - {name: "tree 12", center: [9.9, 15.08, 5], semi_axes: [0.56, 0.56, 5], exponents: [2, 2, 10]}
    - {name: "tree 13", center: [4.92, 3.77, 5], semi_axes: [0.33, 0.33, 5], exponents: [2, 2, 10]}
    - {name: "tree 14", center: [16.95, 10.25, 5], semi_axes: [0.32, 0.32, 5], exponents: [2, 2, 10]}
    - {name: "tree 15", center: [8.36, 2.74, 5], semi_axes: [0.56, 0.56, 5], exponents: [2, 2, 10]}
    - {name: "tree 16", center: [8.09, 7.25, 5], semi_axes: [0.45, 0.45, 5], exponents: [2, 2, 10]}
    - {name: "tree 17", center: [3.35, 9.54, 5], semi_axes: [0.35, 0.35, 5], exponents: [2, 2, 10]}
    - {name: "tree 18", center: [14.44, 6.61, 5], semi_axes: [0.45, 0.45, 5], exponents: [2, 2, 10]}
    - {name: "tree 19", center: [18.37, 6.76, 5], semi_axes: [0.47, 0.47, 5], exponents: [2, 2, 10]}
    - {name: "tree 20", center: [1.94, 2.64, 5], semi_axes: [0.46, 0.46, 5], exponents: [2, 2, 10]}
    - {name: "tree 21", center: [1.6, 17.75, 5], semi_axes: [0.36, 0.36, 5], exponents: [2, 2, 10]}
    - {name: "tree 22", center: [15.19, 2.18, 5], semi_axes: [0.49, 0.49, 5], exponents: [2, 2, 10]}
    - {name: "tree 23", center: [10.96, 9.81, 5], semi_axes: [0.34, 0.34, 5], exponents: [2, 2, 10]}
    - {name: "tree 24", center: [12.21, 4.98, 5], semi_axes: [0.58, 0.58, 5], exponents: [2, 2, 10]}
    - {name: "tree 25", center: [13.69, 15.99, 5], semi_axes: [0.5, 0.5, 5], exponents: [2, 2, 10]}
    - {name: "tree 26", center: [7.03, 10.66, 5], semi_axes: [0.42, 0.42, 5], exponents: [2, 2, 10]}
    - {name: "tree 27", center: [11.58, 2.17, 5], semi_axes: [0.48, 0.48, 5], exponents: [2, 2, 10]}
    - {name: "tree 28", center: [4.79, 18.21, 5], semi_axes: [0.43, 0.43, 5], exponents: [2, 2, 10]}
    - {name: "tree 29", center: [5.32, 12.57, 5], semi_axes: [0.54, 0.54, 5], exponents: [2, 2, 10]}
    - {name: "tree 30", center: [18.18, 1.66, 5], semi_axes: [0.5, 0.5, 5], exponents: [2, 2, 10]}
    - {name: "tree 31", center: [9.53, 11.74, 5], semi_axes: [0.39, 0.39, 5], exponents: [2, 2, 10]}
    - {name: "tree 32", center: [11.76, 13.02, 5], semi_axes: [0.34, 0.34, 5], exponents: [2, 2, 10]}
    - {name: "tree 33", center: [12.04, 7.56, 5], semi_axes: [0.33, 0.33, 5], exponents: [2, 2, 10]}
    - {name: "tree 34", center: [4.49, 1.52, 5], semi_axes: [0.35, 0.35, 5], exponents: [2, 2, 10]}
    - {name: "tree 35", center: [3.37, 15.98, 5], semi_axes: [0.52, 0.52, 5], exponents: [2, 2, 10]}
    - {name: "tree 36", center: [9.38, 5.24, 5], semi_axes: [0.31, 0.31, 5], exponents: [2, 2, 10]}
    - {name: "tree 37", center: [7.67, 13.51, 5], semi_axes: [0.37, 0.37, 5], exponents: [2, 2, 10]}
    - {name: "tree 38", center: [6.75, 5.25, 5], semi_axes: [0.32, 0.32, 5], exponents: [2, 2, 10]}
    - {name: "tree 39", center: [18.38, 16.06, 5], semi_axes: [0.35, 0.35, 5], exponents: [2, 2, 10]}
    - {name: "tree 40", center: [1.52, 11.04, 5], semi_axes: [0.3, 0.3, 5], exponents: [2, 2, 10]}
    - {name: "tree 41", center: [13.91, 18.47, 5], semi_axes: [0.37, 0.37, 5], exponents: [2, 2, 10]}
  safety_margin: {value: 0.25, kind: distance}
  screening: {obstacle_distance: 1.5, lift: true}   # smaller NLPs; the dense check adds rows back
  initial_guess: {multi_start: 2, seed: 3}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 2000, max_seconds: 60}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
track:
  controllers: [fb, rff]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity}
  plant:
    arm_length_error: 0.1
    disturbances: {x: "0.3*sin(0.5*t)", y: "0.3", z: "0", theta: "0", phi: "0"}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 50, control_rate: continuous}
