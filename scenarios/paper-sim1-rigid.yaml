# The paper's Simulation 1 (scenarios/paper-sim1.yaml: the same plan, disturbance, arm-length
# error, and start at rest and level at t = 0 with no hover) flown by the vehicle as it is: the
# 6-DOF rigid body (track.plant.model: rigid_body, its yaw held by the documented yaw loop), rotors
# that lag 30 ms up and down and cannot pull (thrust >= 0), a measurement 10 ms old, the
# controller at 500 Hz. Every law in track.controllers knows that vehicle (track.compensation:
# plant): the observer laws feed their observers the rotors' modelled thrust (with a conservative
# 45 ms model, observer_lag), every law predicts over the delay and leads the lag
# (docs/controllers.md, "Laws that know the vehicle").
#
# The gains are the paper's (all poles at -5) and the observers slower than the defaults
# (translational order 2 at 15 rad/s, rotational order 1 at 5 rad/s): on this vehicle faster
# designs fail their attitude guard in the first 0.4 s, because tilting 40-50 deg in pitch and roll
# at once needs a yaw torque to hold psi that rotors with a 0.016 m thrust-to-torque ratio cannot
# give (docs/controllers.md, "Laws that know the vehicle", measured there).
# ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
name: paper-simulation-1-rigid
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 5.0
  cost: min_jerk
  spline: {intervals: 1, order: 12, smoothness: 11}
  collocation: {points: 25, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [5, 11, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0], max: [10, 15, 10]}      # (100)-(102)
    attitude_deg: {min: [-90, -90], max: [90, 90]}     # (103)-(104), [pitch theta, roll phi]
  obstacles:
    - {name: "block 1 (105)", center: [2, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "block 2 (106)", center: [8, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "block 3 (107)", center: [7, 3, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "cylinder 1 (108)", center: [2, 3, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
    - {name: "cylinder 2 (109)", center: [5, 9, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
    - {name: "cylinder 3 (110)", center: [3, 10, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
  safety_margin: {value: 0.1, kind: level_set}        # R = 0.1 of (111)-(116)
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 500}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
track:
  controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}   # (s + 5)^4, (s + 5)^2
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity, form: per_axis, saturation: boundary_layer}
  observer:
    translational: {order: 2, bandwidth: 15}
    rotational: {order: 1, bandwidth: 5}
  min_thrust_acceleration: 1.0
  compensation: {actuator: plant, measurement_delay: 0.01, rigid_body: true, observer_lag: 0.045}
  plant:
    model: rigid_body
    actuator: {layout: x, lag: 0.03}
    measurement_delay: 0.01
    arm_length_error: 0.4
    disturbances: {x: "cos(2*t)+1", y: "cos(2*t)+1", z: "cos(2*t)+1", theta: "0", phi: "0"}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: 500}
