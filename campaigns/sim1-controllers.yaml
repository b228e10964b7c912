# The paper's Simulation 1 (scenarios/paper-sim1.yaml) as a distribution instead of one run: the
# reference is planned once, then every run draws a disturbance, an arm-length error and a mass
# and tracks the reference with every controller of the scenario.
#
# The paper's disturbance d_x = d_y = d_z = cos(2 t) + 1 N becomes A cos(w t + p) + A: amplitude
# A around the paper's 1 N, frequency w around its 2 rad/s, any phase p. The arm-length error
# Delta_l / l goes up to the robust design's alpha = 0.4 (the paper's case is the upper end).
# The mass varies around 0.5 kg: a fleet of vehicles whose controllers each know their own mass.
# The measurement-noise seed of each run is drawn too (the scenario has no noise: it changes
# nothing here). docs/reproduction.md, "Campaigns", has the results.
name: sim1-controllers
base: ../scenarios/paper-sim1.yaml
mode: track
runs: 1000
seed: 20260101
set:
  track.controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]
  track.plant.disturbances.x: "A*cos(w*t + p) + A"
  track.plant.disturbances.y: "A*cos(w*t + p) + A"
  track.plant.disturbances.z: "A*cos(w*t + p) + A"
parameters:
  A: {uniform: [0.5, 1.5]}         # amplitude [N]
  w: {uniform: [1.0, 3.0]}         # angular frequency [rad/s]
  p: {uniform: [0, 6.283185307179586]}   # phase [rad]
sample:
  track.plant.arm_length_error: {uniform: [0.0, 0.4]}
  vehicle.mass: {normal: {mean: 0.5, std: 0.05}, truncate: [0.4, 0.6]}
