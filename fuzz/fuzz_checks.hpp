// The properties the fuzzers check, shared with tests/hardening/test_fuzz_regressions.cpp (which
// replays every stored input under GCC and the sanitizers of the test build).
//
// For any bytes at all, the scenario loader and the plan readers either accept the input, and
// then what they return is usable (finite, positive where it must be), or throw InputError whose
// message starts with the file name (file:line:column: key: ...). Any other exception, a crash, a
// hang or a sanitizer report is a bug. Each check returns "" when the property holds, else what
// went wrong.
#pragma once

#include <cmath>
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "input_error.hpp"
#include "plan_io.hpp"
#include "scenario.hpp"

namespace flatquad::fuzz {

namespace detail {

inline std::string check_message(const cli::InputError& e, const std::string& file) {
  const std::string what = e.what();
  if (what.rfind(file, 0) != 0) return "InputError without the file name first: " + what;
  if (what.size() <= file.size() + 2) return "InputError without a message: " + what;
  return "";
}

/// Evaluates the trajectory at both ends and in the middle: finite jets.
inline std::string check_trajectory(const FlatTrajectory& t) {
  if (!(std::isfinite(t.t0()) && std::isfinite(t.tf()) && t.tf() > t.t0())) {
    return "accepted a trajectory with t0 = " + std::to_string(t.t0()) +
           ", tf = " + std::to_string(t.tf());
  }
  for (const double s : {t.t0(), 0.5 * (t.t0() + t.tf()), t.tf()}) {
    const FlatJet J = t.jet<4>(s);
    if (!J.allFinite())
      return "accepted a trajectory that is not finite at t = " + std::to_string(s);
  }
  return "";
}

/// Runs `check` (which returns "" or what it found wrong) and turns what it throws into the
/// verdict: an InputError must name `file` first; anything else is a finding.
template <class Check>
std::string guarded(const std::string& file, Check&& check) {
  try {
    return check();
  } catch (const cli::InputError& e) {
    return check_message(e, file);
  } catch (const std::bad_alloc&) {
    return "out of memory (a size limit is missing)";
  } catch (const std::exception& e) {
    return std::string("unexpected exception: ") + e.what();
  } catch (...) {
    return "unexpected non-standard exception";
  }
}

}  // namespace detail

/// The scenario loader with the option sets of flatquad-plan, flatquad-track --plan and
/// flatquad-track planning in-process.
inline std::string check_scenario(const std::string& text) {
  const std::string file = "fuzz.yaml";
  const cli::LoadOptions option_sets[] = {
      {true, false, false}, {false, true, false}, {true, true, true}};
  for (const cli::LoadOptions& options : option_sets) {
    const std::string bad = detail::guarded(file, [&]() -> std::string {
      const cli::Scenario s = cli::load_scenario_text(text, file, options);
      const VehicleParameters& v = s.problem.vehicle;
      for (const double p :
           {v.mass, v.inertia_x, v.inertia_y, v.inertia_z, v.arm_length, v.gravity}) {
        if (!(std::isfinite(p) && p > 0.0))
          return "accepted a vehicle parameter " + std::to_string(p);
      }
      if (s.has_plan) {
        const double T =
            s.problem.horizon.free ? s.problem.horizon.max : s.problem.horizon.duration;
        if (!(std::isfinite(T) && T > 0.0)) return "accepted a horizon " + std::to_string(T);
      }
      return "";
    });
    if (!bad.empty()) return bad;
  }
  return "";
}

/// The plan-CSV reader and the C4 interpolation flatquad-track builds from it.
inline std::string check_plan_csv(const std::string& text) {
  const std::string file = "fuzz.csv";
  return detail::guarded(file, [&]() -> std::string {
    const cli::PlanSamples samples = cli::read_plan_csv_text(text, file);
    for (std::size_t i = 1; i < samples.t.size(); ++i) {
      if (!(samples.t[i] > samples.t[i - 1])) return "accepted non-increasing time";
    }
    return detail::check_trajectory(cli::trajectory_from_samples(samples, file));
  });
}

/// The plan-summary (JSON) reader, through a file at `path` (it must end in ".json").
inline std::string check_plan_json(const std::string& text, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return "";  // not the reader's fault
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  std::fclose(f);
  if (!written) return "";
  return detail::guarded(path, [&]() -> std::string {
    const cli::LoadedPlan plan = cli::read_plan_file(path);
    if (plan.status != "verified" && plan.status != "unverified") {
      return "accepted a plan with status '" + plan.status + "'";
    }
    return detail::check_trajectory(plan.trajectory);
  });
}

}  // namespace flatquad::fuzz
