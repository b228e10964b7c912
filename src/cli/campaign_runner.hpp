// One run of a campaign (docs/campaign.md, "runs.csv"): its draws applied to the base scenario,
// the scenario loaded by the same loader as flatquad-plan and flatquad-track, then planned
// and/or tracked through the CLI's bridges (backends.hpp). The row it gives is a function of
// (campaign, run index) only, apart from the columns ending in `_seconds`.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "backends.hpp"  // FlatTrajectory, through the CLI's bridge to the planner
#include "campaign_spec.hpp"

namespace flatquad::cli::campaign {

/// The columns of runs.csv, in order.
std::vector<std::string> run_columns(const CampaignSpec& spec);

/// Values of the run_status column.
inline constexpr const char* kRunOk = "ok";
inline constexpr const char* kRunInvalidScenario = "invalid scenario";
inline constexpr const char* kRunSceneIncomplete = "scene incomplete";
inline constexpr const char* kRunInternalError = "internal error";
/// The status of a controller that had nothing to track (its run's plan failed).
inline constexpr const char* kNoPlan = "no plan";

/// Run i's draws and the scenario text they give.
struct RealizedRun {
  std::uint64_t seed = 0;
  std::vector<std::string> drawn;  ///< the sampled cells of the row, in run_columns order
  std::string scenario_text;
  ExpressionConstants constants;
  std::string invalid_status;  ///< kRunSceneIncomplete, or "" when the scene was placed
  std::string invalid_message;
};

RealizedRun realize_run(const CampaignSpec& spec, long long index);

/// What every run shares: the spec and, in mode track, the reference planned once.
struct RunContext {
  const CampaignSpec* spec = nullptr;
  std::optional<FlatTrajectory> reference;
};

/// Plans the reference of mode track from the base (with set:). Returns the trajectory, or
/// nothing and the reason in `*why`.
std::optional<FlatTrajectory> plan_reference(const CampaignSpec& spec, std::string* why);

/// True when a row records a failure: a run whose scenario was invalid, a plan that is not
/// verified, a controller whose status is not ok.
bool row_failed(const CampaignSpec& spec, const std::vector<std::string>& row);

/// Runs run `index` and returns its row cells (run_columns order). Never throws: a failure of
/// the run is in its cells.
std::vector<std::string> execute_run(const RunContext& context, long long index);

}  // namespace flatquad::cli::campaign
