// flatquad.Controller: one of the six flatness-based controllers (control/flatness_controllers.hpp)
// as a stateful step for the user's own simulator; fb_dob and ff_dob carry their disturbance
// observer (control/observer_controller.hpp). The options are read by the scenario loader from
// the same keys as a scenario's track section, so they are validated and reported alike.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "flatquad/control/compensated_controller.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/observer_controller.hpp"

namespace flatquad::python {

namespace {

constexpr const char* kControllerFile = "<Controller>";

class ControllerHandle {
 public:
  ControllerHandle(ControllerKind kind, const cli::Scenario& s)
      : controller_(FlatnessController(kind, s.problem.vehicle, s.track.controller)) {
    if (s.track.compensation.enabled()) {
      compensated_.emplace(*controller_, DisturbanceObserver(s.problem.vehicle, s.track.observer),
                           s.track.compensation);
    } else if (controller_->observer()) {
      observer_.emplace(*controller_, DisturbanceObserver(s.problem.vehicle, s.track.observer));
    }
    const int needed = controller_->reference_order() + 1;
    jet_expected_ = "an array (3, k) with " + std::to_string(needed) +
                    " <= k <= 7 (row: x, y, z; column: derivative 0, 1, ...; this controller "
                    "reads derivatives up to " +
                    std::to_string(needed - 1) + ")";
  }

  const FlatnessController& controller() const { return *controller_; }
  bool has_observer() const { return controller_->observer(); }
  bool compensated() const { return compensated_.has_value(); }

  void reset(double t, py::handle measurement, const py::object& estimate) {
    const State X = state_of(measurement, "Controller.reset: measurement");
    DisturbanceEstimate w;
    if (!estimate.is_none()) {
      static const std::string expected =
          "the disturbance estimate (w_x, w_y, w_z [m/s^2], w_theta, w_phi [rad/s^2]), 5 numbers";
      const DoubleArray e = real_vector(estimate, 5, "Controller.reset: estimate", expected);
      w.translational.col(0) << e.data()[0], e.data()[1], e.data()[2];
      w.rotational << e.data()[3], e.data()[4];
    }
    if (compensated_) {
      if (!estimate.is_none()) {
        throw Error(
            "Controller.reset: estimate: a law with track.compensation starts its observer from "
            "zero (no warm start)");
      }
      compensated_->reset();
    }
    if (observer_) observer_->reset(t, X, w);
    last_ = ControlOutput{};
  }

  py::array_t<double> step(double t, py::handle measurement, py::handle reference_jet) {
    const State X = state_of(measurement, "Controller.step: measurement");
    const ReferenceJet Fd = jet_of(reference_jet);
    if (compensated_) {
      last_ = compensated_->step(t, X, Fd);
    } else {
      last_ = observer_ ? observer_->step(t, X, Fd) : (*controller_)(Fd, X);
    }
    py::array_t<double> u(3);
    double* p = u.mutable_data();
    for (int i = 0; i < 3; ++i) p[i] = last_.u[i];
    return u;
  }

  void set_applied_input(py::handle input) {
    static const std::string expected = "the inputs (u1 [N], u2, u3 [N m]), 3 numbers";
    const DoubleArray u = real_vector(input, 3, "Controller.set_applied_input: u", expected);
    if (compensated_) {
      throw Error(
          "Controller.set_applied_input: a law with track.compensation models what its rotors "
          "apply; it takes nothing more");
    }
    if (observer_) observer_->set_applied_input(Input(u.data()[0], u.data()[1], u.data()[2]));
  }

  const ControlOutput& last() const { return last_; }
  py::object estimate() const {
    if (!controller_->observer()) return py::none();
    const DisturbanceEstimate w = compensated_ ? compensated_->estimate() : observer_->estimate();
    const Eigen::Matrix<double, 5, 1> d = w.in_disturbance_units(controller_->vehicle());
    py::array_t<double> out(5);
    for (int i = 0; i < 5; ++i) out.mutable_data()[i] = d[i];
    return std::move(out);
  }

 private:
  static State state_of(py::handle measurement, const char* what) {
    static const std::string expected =
        "the state (x, vx, y, vy, z, vz, theta, theta_dot, phi, phi_dot), 10 numbers";
    const DoubleArray X = real_vector(measurement, 10, what, expected);
    return Eigen::Map<const State>(X.data());
  }

  ReferenceJet jet_of(py::handle value) const {
    const int needed = controller_->reference_order() + 1;
    const char* what = "Controller.step: reference_jet";
    const DoubleArray jet = real_array(value, what, jet_expected_);
    if (jet.ndim() != 2 || jet.shape(0) != 3 || jet.shape(1) < needed || jet.shape(1) > 7) {
      wrong_shape(value, jet, what, jet_expected_);
    }
    ReferenceJet Fd = ReferenceJet::Zero();
    const auto r = jet.unchecked<2>();
    for (py::ssize_t a = 0; a < 3; ++a) {
      for (py::ssize_t k = 0; k < jet.shape(1); ++k) Fd(a, k) = r(a, k);
    }
    return Fd;
  }

  std::optional<FlatnessController> controller_;
  std::optional<ObserverController> observer_;
  std::optional<CompensatedController> compensated_;  // track.compensation: the law's own vehicle
  ControlOutput last_;
  std::string jet_expected_;  // what reference_jet must be, for the message
};

py::array_t<double> array_of(const double* data, py::ssize_t n) {
  py::array_t<double> out(n);
  std::copy(data, data + n, out.mutable_data());
  return out;
}

ControllerHandle make_controller(const std::string& kind, const py::object& vehicle,
                                 const py::object& gains, const py::object& robust,
                                 const py::object& observer, const py::kwargs& options) {
  py::dict root;
  root["name"] = "controller";
  if (vehicle.is_none()) {
    py::dict v;  // the paper's AR-Drone (docs/scenario.md, "vehicle")
    v["mass"] = 0.5;
    v["inertia"] = py::make_tuple(0.002, 0.002, 0.004);
    v["arm_length"] = 0.2;
    v["gravity"] = 9.81;
    root["vehicle"] = v;
  } else {
    root["vehicle"] = vehicle;
  }
  py::dict track;
  py::list controllers;
  controllers.append(kind);
  track["controllers"] = controllers;
  if (!gains.is_none()) track["gains"] = gains;
  if (!robust.is_none()) track["robust"] = robust;
  if (!observer.is_none()) track["observer"] = observer;
  for (const auto& item : options) track[item.first] = item.second;
  // A stepped Controller is sampled by its caller: the loader's "compensation needs the sampled
  // loop" holds by construction, so a rate is given for the check (the Controller never uses it).
  if (options.contains("compensation") && !options.contains("integrator")) {
    py::dict integrator;
    integrator["control_rate"] = 1000.0;
    track["integrator"] = integrator;
  }
  root["track"] = track;
  cli::LoadOptions o;
  o.require_plan = false;
  o.require_track = true;
  const std::string text = mapping_to_yaml(root, kControllerFile);
  const cli::Scenario s = cli::load_scenario_text(text, kControllerFile, o);
  return ControllerHandle(s.track.controllers.front(), s);
}

}  // namespace

void bind_controller(py::module_& m) {
  py::class_<ControllerHandle>(m, "Controller", R"doc(One flatness-based tracking controller,
stepped by the caller (docs/controllers.md):

    c = flatquad.Controller("rff", robust={"beta": 1.0})
    u = c.step(t, measurement, trajectory.jet(t, 6))   # measurement: x, vx, y, vy, z, vz, ...

kind: 'fb', 'ff', 'rfb', 'rff', 'fb_dob' or 'ff_dob'. vehicle, gains, robust, observer and
any other key of a scenario's track section (poles, feedforward_reconstruction,
attitude_limit, attitude_limit_deg) take the same values as in YAML (docs/scenario.md,
"track"), checked by the same loader: a bad value raises ScenarioError naming the key (e.g.
'track.gains.x'). vehicle defaults to the paper's AR-Drone. rfb and rff need robust.beta.

fb_dob and ff_dob are stateful: their disturbance observer is propagated between steps under
the last input (zero-order hold) and corrected with each measurement; the first step (or
reset) starts it. The other kinds are static: reset does nothing for them.

compensation={...} (or 'plant' with Controller.from_scenario) gives the law a model of the
vehicle: rotor lag and limits, a measurement delay, the rigid body (docs/controllers.md, "Laws
that know the vehicle"; the keys of track.compensation). The law then keeps its own model of
the rotors and of the commands it sent: step(t, measurement, jet) takes the measurement as it
arrives (measurement_delay old) and the reference jet at t, and returns the command to send;
nothing more is needed (set_applied_input refuses).)doc")
      .def(py::init(&make_controller), py::arg("kind"), py::arg("vehicle") = py::none(),
           py::arg("gains") = py::none(), py::arg("robust") = py::none(),
           py::arg("observer") = py::none())
      .def_static(
          "from_scenario",
          [](const ScenarioHandle& scenario, const std::string& kind) {
            ControllerKind k = ControllerKind::kFeedback;
            if (!controller_kind_from_string(kind, &k)) {
              throw Error(
                  "Controller.from_scenario: expected fb, ff, rfb, rff, fb_dob or "
                  "ff_dob, got '" +
                  kind + "'");
            }
            cli::LoadOptions o;
            o.require_plan = false;
            o.require_track = true;
            const cli::Scenario s =
                scenario.scenario.has_track ? scenario.scenario : reload(scenario, o);
            return ControllerHandle(k, s);
          },
          py::arg("scenario"), py::arg("kind"),
          "The controller `kind` with the vehicle and the options of the scenario's track section "
          "(gains, robust, observer, ...; the defaults where it leaves them out).")
      .def_property_readonly(
          "kind", [](const ControllerHandle& c) { return to_string(c.controller().kind()); },
          "The controller's name.")
      .def_property_readonly(
          "reference_order",
          [](const ControllerHandle& c) { return c.controller().reference_order(); },
          "The highest reference derivative step() reads (4, or 6 for the vector robust form).")
      .def_property_readonly("has_observer", &ControllerHandle::has_observer,
                             "fb_dob, ff_dob: a disturbance observer.")
      .def_property_readonly("compensated", &ControllerHandle::compensated,
                             "The law models the vehicle (track.compensation).")
      .def("reset", &ControllerHandle::reset, py::arg("t"), py::arg("measurement"),
           py::arg("estimate") = py::none(),
           "Starts the observer at time t [s] consistent with the measured state (no "
           "innovation), with an initial disturbance estimate (w_x, w_y, w_z [m/s^2], w_theta, "
           "w_phi [rad/s^2]; zero by default). Nothing to do for kinds without an observer.")
      .def("step", &ControllerHandle::step, py::arg("t"), py::arg("measurement"),
           py::arg("reference_jet"),
           "One control step at time t [s]: measurement is the state in the library's order "
           "(x, vx, y, vy, z, vz, theta, theta_dot, phi, phi_dot) [m, m/s, rad, rad/s] "
           "(docs/conventions.md), reference_jet an array (3, k) "
           "of the reference's derivatives 0..k-1 (Trajectory.jet(t, 6)); returns the inputs "
           "(u1 [N], u2, u3 [N m]). A domain guard or a non-finite value gives zero inputs and "
           "a status other than 'ok' (the status property), as in C++.")
      .def("set_applied_input", &ControllerHandle::set_applied_input, py::arg("u"),
           "The input the actuators really applied since the last step (saturation, an "
           "override), for the observer's next prediction. Nothing to do without an observer.")
      .def_property_readonly(
          "status", [](const ControllerHandle& c) { return to_string(c.last().status); },
          "The last step's status: 'ok' or the guard that stopped it.")
      .def_property_readonly(
          "ok", [](const ControllerHandle& c) { return c.last().status == ControlStatus::kOk; },
          "The last step's inputs are valid.")
      .def_property_readonly(
          "error", [](const ControllerHandle& c) { return array_of(c.last().error.data(), 10); },
          "The last step's tracking error (e1, e1', e1'', e1''', e2, .., e2''', e3, e3') of (54).")
      .def_property_readonly(
          "estimate", &ControllerHandle::estimate,
          "fb_dob, ff_dob: the observer's disturbance estimate after the last step in the units "
          "of d (dx, dy, dz [N], dtheta, dphi [N at the arm]), as track_<name>.csv's *_hat "
          "columns; None for the other kinds.");
}

}  // namespace flatquad::python
