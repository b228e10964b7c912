# The paper's Simulation 2, minimum-time trajectory (117), with its worst-case tracking experiment
# (Sec. 7.2, Fig. 14).
#
# Planning: Simulation 1's problem (same room, obstacles, boundary states, spline N = 1, r = 12,
# s = 11, 25 CGL points) with the time as the cost. Minimum time is not well posed without limits
# on what the vehicle can do (the optimal horizon shrinks towards zero), and the paper states none
# (it reports tf = 4.5 s). The bounds used here, not in the paper:
#   thrust u1 in [0, 10] N           thrust-to-weight of about 2 for the 0.5 kg AR-Drone
#   torques |u2|, |u3| <= 0.1 N m    angular accelerations up to (l/I) 0.1 = 10 rad/s^2
#   body rates |theta'|, |phi'| <= 3 rad/s (172 deg/s)
# The horizon is free in [1, 20] s, starting from 5 s.
#
# Tracking, the paper's "worst case" (after Mallavalli and Fekih): a 50 % error in the arm length,
# measurement noise and the periodic wind (119)-(120), with the larger gains printed in Sec. 7.2.
# Values the paper does not give, chosen here:
#   - (119)-(120) are read literally in the model (63)-(67), where d_x, d_y, d_z are forces [N]
#     and d_theta, d_phi forces at the arm [N] (ERRATA item 25; the paper's "m/sec" and "rad/sec"
#     are inconsistent with its model): d_x = d_y = d_z = 0.01 (10 + 5 sin(2 pi t)) N and
#     d_theta = d_phi = 0.1 (10 + 5 sin(2 pi t)) N. The latter is large: (l/Iy) d_theta is an
#     angular acceleration of 100 to 150 rad/s^2 that the feedback must reject.
#   - alpha = 0.5, the bound the controllers assume, equal to the true error of 50 %.
#   - beta = 1: the matched part of the wind is d/M <= 0.3 m/s^2, so beta = 1 bounds it with a
#     margin of 3. ERRATA item 22 shows the full Lyapunov bound would need beta in the hundreds
#     (sigma / epsilon near 1e4, a very stiff loop); that is not what the paper's figures show.
#   - noise: sigma = 1 mm in position, 1 cm/s in velocity, 0.1 deg in attitude and 0.5 deg/s in
#     the body rates (typical of motion capture indoors), held at 1 kHz, seed 1.
#   - epsilon = 0.1 and Q = I as in Simulation 1.
# ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
name: paper-simulation-2-min-time
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: {min: 1.0, max: 20.0, initial: 5.0}
  cost: min_time
  spline: {intervals: 1, order: 12, smoothness: 11}
  collocation: {points: 25, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [5, 11, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0], max: [10, 15, 10]}
    attitude_deg: {min: [-90, -90], max: [90, 90]}
    thrust: {min: 0.0, max: 10.0}                    # N, not in the paper
    torques: {min: [-0.1, -0.1], max: [0.1, 0.1]}    # [u2, u3] N m, not in the paper
    rates: {min: [-3, -3], max: [3, 3]}              # [theta', phi'] rad/s, not in the paper
  obstacles:
    - {name: "block 1 (105)", center: [2, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "block 2 (106)", center: [8, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "block 3 (107)", center: [7, 3, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: "cylinder 1 (108)", center: [2, 3, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
    - {name: "cylinder 2 (109)", center: [5, 9, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
    - {name: "cylinder 3 (110)", center: [3, 10, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
  safety_margin: {value: 0.1, kind: level_set}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 1000}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
track:
  controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]
  gains: {x: [10000, 4000, 500, 40], y: [10000, 4000, 500, 40], z: [100, 20]}   # Sec. 7.2
  robust: {alpha: 0.5, beta: 1.0, epsilon: 0.1, Q: identity, form: per_axis, saturation: boundary_layer}
  plant:
    arm_length_error: 0.5
    disturbances:
      x: "0.01*(10+5*sin(2*pi*t))"        # (119), N
      y: "0.01*(10+5*sin(2*pi*t))"
      z: "0.01*(10+5*sin(2*pi*t))"
      theta: "0.1*(10+5*sin(2*pi*t))"     # (120), N at the arm
      phi: "0.1*(10+5*sin(2*pi*t))"
    noise: {position: 0.001, velocity: 0.01, attitude_deg: 0.1, rates_deg: 0.5, seed: 1, rate: 1000}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: continuous}
