# The rigid-body Simulation 1 (scenarios/paper-sim1-rigid.yaml) over the vehicles it may meet: the
# laws stay configured for 30 ms of rotor lag and a 10 ms old measurement (track.compensation as
# the base writes it), while each run's vehicle draws its true rotor lag (0-50 ms, up and down
# together), its true measurement delay (0-20 ms), its mass (+-20 % around 0.5 kg: a fleet whose
# controllers each know their own mass) and its disturbance (the paper's cos(2 t) + 1 N as
# A cos(w t + p) + A). docs/controllers.md, "Margins", has the results.
name: vehicle-robustness
base: ../scenarios/paper-sim1-rigid.yaml
mode: track
runs: 1000
seed: 20261221
set:
  track.controllers: [fb, fb_dob]
  track.compensation: {actuator: {layout: x, lag: 0.03}, measurement_delay: 0.01, rigid_body: true, observer_lag: 0.045}
  track.plant.disturbances.x: "A*cos(w*t + p) + A"
  track.plant.disturbances.y: "A*cos(w*t + p) + A"
  track.plant.disturbances.z: "A*cos(w*t + p) + A"
parameters:
  A: {uniform: [0.5, 1.5]}         # amplitude [N]
  w: {uniform: [1.0, 3.0]}         # angular frequency [rad/s]
  p: {uniform: [0, 6.283185307179586]}   # phase [rad]
sample:
  track.plant.actuator.lag: {uniform: [0.0, 0.05]}
  track.plant.measurement_delay: {uniform: [0.0, 0.02]}
  vehicle.mass: {uniform: [0.4, 0.6]}
