// A campaign file (docs/campaign.md): the base scenario, the mode, what is sampled and how,
// loaded and checked completely before any run starts. Every problem is an InputError naming
// the campaign file, line:column and key; a key path or value that the scenario loader would
// reject is found here too, by loading the base with every sampled key at a typical value
// (CampaignSpec::check_scenarios).
//
// The resolved campaign (resolved_yaml) is the campaign with its base scenario inline and
// --runs/--seed applied; its hash identifies the campaign (shards of one campaign have the same
// hash, merge refuses others). The resolved file is itself a valid campaign file with the same
// hash.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "campaign_random.hpp"
#include "campaign_scene.hpp"
#include "campaign_tree.hpp"
#include "flatquad/control/controller_options.hpp"
#include "input_error.hpp"
#include "scenario.hpp"

namespace flatquad::cli::campaign {

enum class Mode { kTrack, kPlan, kPlanAndTrack };
const char* to_string(Mode mode);

/// A scalar value of a `choice:` list, as written (quoted or not).
struct ScalarValue {
  std::string text;
  bool quoted = false;
  YAML::Node node() const;
};

/// One key of `sample:`.
struct SampleEntry {
  std::string path;  ///< canonical key path, also the runs.csv column
  std::vector<PathStep> steps;
  Distribution distribution;
  std::vector<ScalarValue> choices;  ///< Distribution::kChoice
  SourceLocation where;              ///< the key in the campaign file
};

/// One key of `parameters:` (a named constant of the disturbance expressions).
struct ParameterEntry {
  std::string name;
  Distribution distribution;
  SourceLocation where;
};

/// One key of `set:` (a fixed override applied before sampling).
struct SetEntry {
  std::string path;
  std::vector<PathStep> steps;
  std::string value_yaml;  ///< the value as YAML text (parsed again per run: no shared nodes)
  SourceLocation where;
};

/// --runs and --seed from the command line (they replace the file's values).
struct CampaignOverrides {
  std::optional<long long> runs;
  std::optional<std::uint64_t> seed;
};

/// Largest number of runs of one campaign.
inline constexpr long long kMaxRuns = 1000000000LL;

struct CampaignSpec {
  std::string file;  ///< the campaign file as given (messages)
  std::string name;
  std::string description;
  Mode mode = Mode::kTrack;
  long long runs = 0;
  std::uint64_t seed = 1;
  std::string base_label;     ///< the base file as given, or "<file> (inline base)"
  std::string base_text;      ///< the base scenario as YAML text (inline in resolved_yaml)
  std::string run_base_text;  ///< base_text with `set:` applied: where every run starts
  std::vector<SetEntry> set;
  std::vector<SampleEntry> sample;
  std::vector<ParameterEntry> parameters;
  std::optional<SceneSpec> scene;
  /// Plan modes: the planner backends each run plans with (plan_and_track: exactly one).
  std::vector<std::string> solvers;
  /// Track modes: the controllers of the base scenario (after `set:`), in its order.
  std::vector<ControllerKind> controllers;
  /// Track modes, unless track.plant.noise.seed is sampled: each run's noise seed is drawn.
  bool draw_noise_seed = false;

  std::string resolved_yaml;  ///< campaign.yaml as written to the output directory
  std::string hash;           ///< 16 hex digits

  bool plans() const { return mode != Mode::kTrack; }
  bool tracks() const { return mode != Mode::kPlan; }
  /// What the scenario loader must require of each run's scenario (without constants).
  LoadOptions load_options() const;
  /// The parameters at their central values (the reference plan of mode track, the load check).
  ExpressionConstants central_constants() const;
};

/// The version of the tool, written into the resolved campaign and part of its hash.
const char* tool_version();

/// Reads and checks a campaign file. Throws InputError.
CampaignSpec load_campaign_file(const std::string& path, const CampaignOverrides& overrides = {});
/// The same from text; `file` names it in messages, relative base paths are relative to its
/// directory.
CampaignSpec load_campaign_text(const std::string& text, const std::string& file,
                                const CampaignOverrides& overrides = {});

/// The hash recorded in a resolved campaign.yaml (its `resolved.hash`), "" when absent.
/// Throws InputError when the text is not YAML.
std::string recorded_hash(const std::string& text, const std::string& file);

}  // namespace flatquad::cli::campaign
