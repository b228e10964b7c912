// One run of a campaign as a scenario file of its own, which flatquad-plan and flatquad-track
// read: how a user looks at one run (a failure, an outlier of the time or error distribution)
// outside the campaign, with the CLI's figures and verbose output (docs/campaign.md,
// "Reproducing one run"). The file reproduces the run's row: the same draws, the same scene, the
// campaign's random parameters written as numbers into the disturbance expressions.
#pragma once

#include <string>

#include "campaign_spec.hpp"

namespace flatquad::cli::campaign {

/// `expression` (muParser syntax) with every name of `constants` replaced by its value in
/// parentheses, written with round-trip digits (so the expression evaluates to the same bits);
/// numbers, t, pi, e and function names are left as they are.
std::string substitute_constants(const std::string& expression,
                                 const ExpressionConstants& constants);

struct ExportedScenario {
  std::string text;     ///< the scenario file, with a comment header saying how to use it
  std::string warning;  ///< non-empty when the run has no scenario to plan (an incomplete scene)
};

/// Run `index` of the campaign (0 <= index < spec.runs) as a scenario file.
ExportedScenario run_scenario(const CampaignSpec& spec, long long index);

/// Mode track: the scenario of the reference every run tracks (the base with `set:`, the
/// parameters at their central values), planned once by the campaign.
ExportedScenario reference_scenario(const CampaignSpec& spec);

}  // namespace flatquad::cli::campaign
