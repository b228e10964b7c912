// Real-time contract of the controller step (issue 6): after the first call, a tracker step
// (reference jet from the FlatTrajectory + control law) allocates nothing on the heap, for every
// controller (FB, FF, RFB, RFF, the vector robust form, the FF and saturation variants), at
// states along a perturbed path, inside and outside the reference's interval. The counting global
// operator new is tests/support/allocation_counter.cpp.
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control_test_support.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/observer_tracker.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/flatness/flatness_map.hpp"

namespace {

using namespace flatquad;
using flatquad::testing::heap_allocations;

struct Variant {
  std::string name;
  ControllerKind kind;
  ControllerOptions options;
};

std::vector<Variant> variants() {
  ControllerOptions vector_form;
  vector_form.robust.form = RobustForm::kVector;
  ControllerOptions vector_smooth = vector_form;
  vector_smooth.robust.saturation = RobustSaturation::kSmooth;
  ControllerOptions thrust;
  thrust.feedforward_reconstruction = FeedforwardReconstruction::kAppliedThrust;
  ControllerOptions zero;
  zero.robust.derivatives = RobustDerivatives::kZero;
  return {
      {"fb", ControllerKind::kFeedback, {}},
      {"ff", ControllerKind::kFeedforward, {}},
      {"rfb", ControllerKind::kRobustFeedback, {}},
      {"rff", ControllerKind::kRobustFeedforward, {}},
      {"rfb/vector", ControllerKind::kRobustFeedback, vector_form},
      {"rff/vector/smooth", ControllerKind::kRobustFeedforward, vector_smooth},
      {"ff/applied-thrust", ControllerKind::kFeedforward, thrust},
      {"rff/zero-derivatives", ControllerKind::kRobustFeedforward, zero},
      {"fb_dob", ControllerKind::kFeedbackObserver, {}},
      {"ff_dob", ControllerKind::kFeedforwardObserver, {}},
      {"ff_dob/applied-thrust", ControllerKind::kFeedforwardObserver, thrust},
  };
}

TEST(StepAllocations, CounterSeesAllocations) {
  // The counter can fail this file's tests: a vector's buffer is counted.
  const long before = heap_allocations();
  std::vector<double>* v = new std::vector<double>(100, 1.0);
  const long after = heap_allocations();
  delete v;
  EXPECT_GT(after - before, 0);
}

TEST(StepAllocations, NoAllocationPerStepAfterTheFirst) {
  static_assert(
      noexcept(std::declval<const TrajectoryTracker<>&>()(0.0, std::declval<const State&>())));
  const VehicleParameters vehicle;
  const FlatTrajectory reference = flatquad::testing::curved_trajectory(5.0);
  const FlatnessMap map(vehicle);
  constexpr int kSteps = 20000;
  // measured states: the reference's own state plus a smooth offset, precomputed so that only
  // the step runs inside the counted region
  std::vector<std::pair<double, State>> samples;
  samples.reserve(kSteps);
  for (int i = 0; i < kSteps; ++i) {
    const double t = -0.2 + 5.4 * i / (kSteps - 1);  // through both ends of [0, 5]
    State X = map(reference.jet<4>(t)).state;
    X[state_index::kX] += 0.05 * std::sin(3.0 * t);
    X[state_index::kY] -= 0.04 * std::cos(2.0 * t);
    X[state_index::kZ] += 0.02 * std::sin(t);
    X[state_index::kVx] += 0.1 * std::cos(3.0 * t);
    samples.emplace_back(t, X);
  }
  for (const Variant& variant : variants()) {
    const TrajectoryTracker<> tracker(reference,
                                      FlatnessController(variant.kind, vehicle, variant.options));
    double sink = tracker(samples[0].first, samples[0].second).u[0];  // the first call
    std::array<int, 16> statuses{};
    const long before = heap_allocations();
    for (const auto& [t, X] : samples) {
      const ControlOutput o = tracker(t, X);
      ++statuses[static_cast<std::size_t>(o.status) % statuses.size()];
      sink += o.u[0];
    }
    const long after = heap_allocations();
    EXPECT_EQ(after - before, 0) << variant.name << ": allocations in " << kSteps << " steps";
    // the whole law ran (no early return at a guard): at every step for the per-axis forms; the
    // vector form's algebraic loop fails to converge at a few of these offset states
    const int ok = statuses[static_cast<std::size_t>(ControlStatus::kOk)];
    if (variant.options.robust.form == RobustForm::kPerAxis) {
      EXPECT_EQ(ok, kSteps) << variant.name;
    } else {
      EXPECT_GT(ok, kSteps * 9 / 10) << variant.name;
    }
    for (std::size_t s = 0; s < statuses.size(); ++s) {
      if (statuses[s] > 0 && s != static_cast<std::size_t>(ControlStatus::kOk)) {
        std::printf("%s: %d steps with status %s\n", variant.name.c_str(), statuses[s],
                    to_string(static_cast<ControlStatus>(s)));
      }
    }
    EXPECT_GT(sink, 0.0) << variant.name;
  }
}

TEST(StepAllocations, ObserverStepsAllocateNothingWhateverThePeriod) {
  // fb_dob / ff_dob with their observer: reset, then steps at a varying period (the observer's
  // matrices are recomputed whenever it changes), through the start-up phase and beyond.
  static_assert(
      noexcept(std::declval<ObserverTracker<>&>().step(0.0, std::declval<const State&>())));
  const VehicleParameters vehicle;
  const FlatTrajectory reference = flatquad::testing::curved_trajectory(5.0);
  const FlatnessMap map(vehicle);
  for (const ControllerKind kind :
       {ControllerKind::kFeedbackObserver, ControllerKind::kFeedforwardObserver}) {
    for (int order = 1; order <= kMaxObserverOrder; ++order) {
      ObserverOptions options;
      options.translational.order = order;
      options.rotational.order = order;
      ObserverTracker<> tracker(reference, FlatnessController(kind, vehicle),
                                DisturbanceObserver(vehicle, options));
      State X = map(reference.jet<4>(0.0)).state;
      tracker.reset(0.0, X);
      int ok = 0;
      double t = 0.0, sink = 0.0;
      const long before = heap_allocations();
      for (int i = 0; i < 5000; ++i) {
        t += i % 3 == 0 ? 0.002 : 0.0015;  // two periods, alternating
        X = map(reference.jet<4>(t)).state;
        X[state_index::kVx] += 0.01 * std::sin(5.0 * t);
        const ControlOutput o = tracker.step(t, X);
        ok += o.status == ControlStatus::kOk;
        sink += o.u[0];
      }
      EXPECT_EQ(heap_allocations() - before, 0) << to_string(kind) << " order " << order;
      EXPECT_EQ(ok, 5000) << to_string(kind) << " order " << order;
      EXPECT_GT(sink, 0.0);
    }
  }
}

TEST(StepAllocations, ReferenceJetsAllocateNothing) {
  const FlatTrajectory reference = flatquad::testing::curved_trajectory(5.0);
  std::array<double, 3 * 9> buffer{};
  double sink = 0.0;
  const long before = heap_allocations();
  for (int i = 0; i < 10000; ++i) {
    const double t = -0.5 + 6.0 * i / 9999.0;
    sink += reference.jet<4>(t)(0, 0) + reference.jet<6>(t)(1, 6);
    reference.jet(t, 8, buffer.data(), 3);
    sink += buffer[26] + flat_trajectory_jet(reference, t, 4)(2, 4);
  }
  EXPECT_EQ(heap_allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
