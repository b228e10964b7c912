#include "track_replan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "flatquad/geometry/distance.hpp"
#include "number_format.hpp"

namespace flatquad::cli {

namespace {

bool within_sensing(const Superellipsoid& truth, const Eigen::Vector3d& p, double t,
                    double radius) {
  if (!(radius < kUnbounded)) return true;
  return signed_distance(nominal_surface(truth.at(t)), p) <= radius;
}

// nearest-rank percentile of sorted values
double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, k == 0 ? 0 : k - 1)];
}

std::vector<double> solved_latencies(const ReplanRun& run) {
  std::vector<double> v;
  for (const ReplanRecord& r : run.records) {
    if (r.result.index > 0 && r.result.attempted) v.push_back(r.result.wall_seconds);
  }
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

Superellipsoid predicted_obstacle(const Superellipsoid& truth, double t) {
  if (!truth.moving()) return truth;
  Superellipsoid p = truth;
  p.center = truth.center_at(t);
  p.motion = ObstacleMotion::constant_velocity(truth.motion.offset_at(t).velocity, t);
  return p;
}

ReplanRun run_replanning(const Scenario& scenario, const PlannerLog& log) {
  const ReplanSpec& spec = scenario.track.replan;
  const PlanningProblem& truth = scenario.problem;
  ReplanRun run;
  std::vector<bool> known(truth.obstacles.size(), false);
  auto sense = [&](double t, const Eigen::Vector3d& p) {
    for (std::size_t i = 0; i < truth.obstacles.size(); ++i) {
      if (!known[i] && within_sensing(truth.obstacles[i], p, t, spec.sensing_radius)) {
        known[i] = true;
        run.sightings.push_back({truth.obstacles[i].name, t});
      }
    }
  };
  auto predicted = [&](double t) {
    std::vector<Superellipsoid> out;
    for (std::size_t i = 0; i < truth.obstacles.size(); ++i) {
      if (known[i]) out.push_back(predicted_obstacle(truth.obstacles[i], t));
    }
    return out;
  };
  sense(truth.t0, truth.start.position);
  PlanningProblem first = truth;
  first.obstacles = predicted(truth.t0);
  ReplannerOptions options;
  options.planner = scenario.planner;
  if (log) options.planner.log = log;
  options.window = spec.horizon;
  // track.replan.fallback: a rejected replan tries once more with that solver
  options.fallback_solver = spec.fallback;
  // the replans: their solver, and one replan period per solve at most (a replan that cannot
  // finish before the next one starts is rejected, the plan kept)
  const std::string solver = spec.solver;
  const double period = 1.0 / spec.rate;
  options.customize = [solver, period](int index, PlanningProblem& p, PlannerOptions&) {
    if (index == 0) return;
    if (!solver.empty()) p.solver.name = solver;
    p.solver.max_seconds = std::min(p.solver.max_seconds, period);
  };
  Replanner replanner(first, options);
  ReplanResult r0 = replanner.initialize();
  run.records.push_back({truth.t0, r0});
  run.first = replanner.last_plan();
  if (!r0.accepted) {
    // the first plan's own result, for the report and the exit code
    PlannerOptions o = options.planner;
    run.first = plan(first, o);
    return run;
  }
  run.ok = true;
  // the replans, along the reference
  const double arrival = replanner.arrival_time();
  const ReplannerOptions defaults;
  for (int k = 1;; ++k) {
    const double t = truth.t0 + k / spec.rate;
    const double splice = t + spec.latency;
    if (!(splice + defaults.min_horizon < arrival)) break;
    sense(t, replanner.reference().jet<0>(t).col(0));
    const std::vector<Superellipsoid> obstacles = predicted(t);
    run.records.push_back({t, replanner.update(splice, obstacles)});
  }
  run.reference = replanner.reference();
  // the plan made once at t0 for the obstacles where they start
  const bool any_moving = std::any_of(truth.obstacles.begin(), truth.obstacles.end(),
                                      [](const Superellipsoid& o) { return o.moving(); });
  if (any_moving) {
    PlanningProblem frozen = truth;
    for (Superellipsoid& o : frozen.obstacles) o = o.at(truth.t0);
    const PlanResult fr = plan(frozen, scenario.planner);
    if (fr.has_trajectory() && fr.trajectory.is_bspline()) {
      run.has_frozen = true;
      const FlatTrajectory& traj = fr.trajectory.bspline();
      const int samples = 5000;
      for (int i = 0; i <= samples; ++i) {
        const double t = traj.t0() + traj.duration() * i / samples;
        for (const Superellipsoid& o : truth.obstacles) {
          const double d = signed_distance(nominal_surface(o.at(t)), traj.jet<0>(t).col(0));
          if (d < run.frozen_clearance) {
            run.frozen_clearance = d;
            run.frozen_obstacle = o.name;
            run.frozen_time = t;
          }
        }
      }
    }
  }
  return run;
}

std::string replans_csv(const ReplanRun& run) {
  std::string out;
  for (std::size_t i = 0; i < kReplanCsvColumns.size(); ++i) {
    out += (i ? "," : "") + kReplanCsvColumns[i];
  }
  out += "\n";
  for (const ReplanRecord& rec : run.records) {
    const ReplanResult& r = rec.result;
    const std::string status =
        r.kept ? "kept" : (r.attempted ? to_string(r.status) : "not attempted");
    out += format_number(rec.planned_at) + "," + format_number(r.time) + "," + status + "," +
           (r.accepted ? "1" : "0") + "," + (r.kept ? "1" : "0") + "," + format_number(r.horizon) +
           "," + std::to_string(r.iterations) + "," + format_number(r.solve_seconds) + "," +
           format_number(r.wall_seconds) + "," + format_number(r.cost) + "," +
           format_number(r.planned_clearance) + "," + std::to_string(r.known_obstacles) + "," +
           std::to_string(r.solves) + "," + std::to_string(r.rows) + "," +
           std::to_string(r.predicted_rows) + "," + (r.fallback ? "1" : "0") + "\n";
  }
  return out;
}

std::string replan_obstacles_csv(const Scenario& scenario, const ReplanRun& run, double rate) {
  std::string out = "t,obstacle,x,y,z,known\n";
  if (run.reference.empty()) return out;
  const double t0 = run.reference.t0(), tf = run.reference.tf();
  const int n = static_cast<int>(std::ceil((tf - t0) * rate));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(tf, t0 + k / rate);
    for (const Superellipsoid& ob : scenario.problem.obstacles) {
      bool known = false;
      for (const Sighting& s : run.sightings) known = known || (s.obstacle == ob.name && s.t <= t);
      const Eigen::Vector3d c = ob.center_at(t);
      out += format_number(t) + "," + ob.name + "," + format_number(c[0]) + "," +
             format_number(c[1]) + "," + format_number(c[2]) + "," + (known ? "1" : "0") + "\n";
    }
  }
  return out;
}

std::string replan_segments_csv(const ReplanRun& run) {
  std::string out = "segment,splice_t,t,x,y,z\n";
  const auto& segments = run.reference.segments();
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const FlatTrajectory& traj = segments[k].trajectory;
    const double begin = segments[k].begin;
    for (int i = 0; i <= 50; ++i) {
      const double t = begin + (traj.tf() - begin) * i / 50;
      const Eigen::Vector3d p = traj.jet<0>(t).col(0);
      out += std::to_string(k) + "," + format_number(begin) + "," + format_number(t) + "," +
             format_number(p[0]) + "," + format_number(p[1]) + "," + format_number(p[2]) + "\n";
    }
  }
  return out;
}

Json replan_json(const ReplanSpec& spec, const ReplanRun& run) {
  int updates = 0, solved = 0, accepted = 0, rejected = 0, kept = 0;
  for (const ReplanRecord& rec : run.records) {
    const ReplanResult& r = rec.result;
    if (r.index == 0) continue;
    ++updates;
    if (r.kept) ++kept;
    if (r.attempted) {
      ++solved;
      (r.accepted ? accepted : rejected) += 1;
    }
  }
  const std::vector<double> lat = solved_latencies(run);
  Json sightings = Json::array();
  for (const Sighting& s : run.sightings)
    sightings.push_back({{"obstacle", s.obstacle}, {"t", s.t}});
  Json frozen = nullptr;
  if (run.has_frozen) {
    frozen = {{"clearance", run.frozen_clearance},
              {"obstacle", run.frozen_obstacle},
              {"t", run.frozen_time},
              {"collides", run.frozen_clearance < 0.0}};
  }
  return {{"rate", spec.rate},
          {"horizon", spec.horizon},
          {"solver", spec.solver},
          {"sensing_radius", spec.sensing_radius},
          {"latency", spec.latency},
          {"fallback", spec.fallback.empty() ? "none" : spec.fallback},
          {"updates", updates},
          {"solved", solved},
          {"accepted", accepted},
          {"rejected", rejected},
          {"kept", kept},
          {"segments", static_cast<long long>(run.reference.segments().size())},
          {"latency_p50_seconds", percentile(lat, 0.50)},
          {"latency_p95_seconds", percentile(lat, 0.95)},
          {"latency_p99_seconds", percentile(lat, 0.99)},
          {"latency_max_seconds", lat.empty() ? std::nan("") : lat.back()},
          {"sightings", std::move(sightings)},
          {"frozen_plan", std::move(frozen)}};
}

std::string replan_report_text(const ReplanSpec& spec, const ReplanRun& run) {
  int solved = 0, accepted = 0, kept = 0;
  for (const ReplanRecord& rec : run.records) {
    if (rec.result.index == 0) continue;
    solved += rec.result.attempted ? 1 : 0;
    accepted += rec.result.accepted ? 1 : 0;
    kept += rec.result.kept ? 1 : 0;
  }
  const std::vector<double> lat = solved_latencies(run);
  char buffer[512];
  std::snprintf(
      buffer, sizeof buffer,
      "  replanning    %d updates at %g Hz: %d solved, %d accepted, %d rejected, %d kept; "
      "latency p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
      static_cast<int>(run.records.size()) - 1, spec.rate, solved, accepted, solved - accepted,
      kept, 1e3 * percentile(lat, 0.5), 1e3 * percentile(lat, 0.99),
      lat.empty() ? std::nan("") : 1e3 * lat.back());
  std::string out = buffer;
  if (run.has_frozen) {
    std::snprintf(buffer, sizeof buffer,
                  "  single plan   planned once for the obstacles where they start: clearance "
                  "%.3f m to %s at t = %.2f s%s\n",
                  run.frozen_clearance, run.frozen_obstacle.c_str(), run.frozen_time,
                  run.frozen_clearance < 0.0 ? " (collides)" : "");
    out += buffer;
  }
  return out;
}

}  // namespace flatquad::cli
