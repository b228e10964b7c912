// The closed-loop bridge of backends.hpp: one controller tracking a reference on the plant.
#include "backends.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/simulation/compensated_loop.hpp"
#include "flatquad/simulation/disturbance_expression.hpp"

namespace flatquad::cli {

namespace {

template <class Reference>
SimulationResult track_reference(const TrackSpec& track, ControllerKind kind,
                                 const VehicleParameters& vehicle, const Reference& reference) {
  PlantOptions plant = track.plant;
  bool any = false;
  for (const auto& e : track.disturbance_expressions) any = any || e != "0";
  if (any) {
    // A fresh function per run: each owns its parsers, so runs may execute in parallel.
    const DisturbanceFunction d(track.disturbance_expressions, track.disturbance_constants);
    plant.disturbance = [d](double t) { return d(t); };
  } else {
    plant.disturbance = {};
  }
  FlatnessController controller(kind, vehicle, track.controller);
  if (track.compensation.enabled()) {
    const CompensatedTracker<Reference> tracker(reference, std::move(controller),
                                                DisturbanceObserver(vehicle, track.observer),
                                                track.compensation);
    return simulate_closed_loop(tracker, plant, track.simulation);
  }
  if (controller.observer()) {
    const ObserverTracker<Reference> tracker(reference, std::move(controller),
                                             DisturbanceObserver(vehicle, track.observer));
    return simulate_closed_loop(tracker, plant, track.simulation);
  }
  const TrajectoryTracker<Reference> tracker(reference, std::move(controller));
  return simulate_closed_loop(tracker, plant, track.simulation);
}

}  // namespace

SimulationResult run_tracking(const TrackSpec& track, ControllerKind kind,
                              const VehicleParameters& vehicle, const FlatTrajectory& reference) {
  return track_reference(track, kind, vehicle, reference);
}

SimulationResult run_tracking(const TrackSpec& track, ControllerKind kind,
                              const VehicleParameters& vehicle,
                              const SplicedTrajectory& reference) {
  return track_reference(track, kind, vehicle, reference);
}

}  // namespace flatquad::cli
