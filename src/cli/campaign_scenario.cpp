#include "campaign_scenario.hpp"

#include <cctype>

#include <yaml-cpp/yaml.h>

#include "campaign_runner.hpp"
#include "campaign_tree.hpp"
#include "number_format.hpp"

namespace flatquad::cli::campaign {
namespace {

bool name_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

const char* const kChannels[] = {"x", "y", "z", "theta", "phi"};

// The disturbance expressions of `tree` with the constants written in, quoted as strings.
void write_constants(YAML::Node& tree, const ExpressionConstants& constants) {
  if (constants.empty()) return;
  YAML::Node d = find_at_path(tree, key_path("track.plant.disturbances"));
  if (!d.IsDefined() || !d.IsMap()) return;
  for (const char* channel : kChannels) {
    YAML::Node e = d[channel];
    if (!e.IsDefined() || !e.IsScalar()) continue;
    YAML::Node text(substitute_constants(e.Scalar(), constants));
    text.SetTag("!");  // a string, as the loader reads it
    d[channel] = text;
  }
}

std::string comment_lines(const std::string& text) {
  std::string out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    out += "# " + text.substr(at, end == std::string::npos ? std::string::npos : end - at) + "\n";
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return out;
}

std::string with_name(const std::string& scenario_text, const std::string& name,
                      const ExpressionConstants& constants) {
  YAML::Node tree = YAML::Load(scenario_text);
  tree["name"] = name;
  write_constants(tree, constants);
  return emit_yaml(tree);
}

}  // namespace

std::string substitute_constants(const std::string& expression,
                                 const ExpressionConstants& constants) {
  std::string out;
  std::size_t i = 0;
  const std::size_t n = expression.size();
  while (i < n) {
    const char c = expression[i];
    if (digit(c) || (c == '.' && i + 1 < n && digit(expression[i + 1]))) {
      // A number, exponent included ("1e-3"), so that its letters are not taken for names.
      std::size_t j = i;
      while (j < n && (digit(expression[j]) || expression[j] == '.')) ++j;
      if (j < n && (expression[j] == 'e' || expression[j] == 'E')) {
        std::size_t k = j + 1;
        if (k < n && (expression[k] == '+' || expression[k] == '-')) ++k;
        if (k < n && digit(expression[k])) {
          j = k;
          while (j < n && digit(expression[j])) ++j;
        }
      }
      out.append(expression, i, j - i);
      i = j;
    } else if (name_start(c)) {
      std::size_t j = i;
      while (j < n && name_char(expression[j])) ++j;
      const std::string name = expression.substr(i, j - i);
      const ExpressionConstant* hit = nullptr;
      for (const auto& k : constants) {
        if (k.name == name) hit = &k;
      }
      out += hit ? "(" + format_number(hit->value) + ")" : name;
      i = j;
    } else {
      out += c;
      ++i;
    }
  }
  return out;
}

ExportedScenario run_scenario(const CampaignSpec& spec, long long index) {
  const RealizedRun run = realize_run(spec, index);
  const std::string name = spec.name + "-run-" + std::to_string(index);
  ExportedScenario out;
  std::string header = "flatquad-campaign scenario: run " + std::to_string(index) + " of " +
                       std::to_string(spec.runs) + " of campaign " + spec.name + " (" + spec.file +
                       ", hash " + spec.hash + ", seed " + std::to_string(spec.seed) +
                       "; the run's seed " + std::to_string(run.seed) + ").\n";
  if (!spec.parameters.empty() && spec.tracks()) {
    header += "The campaign's parameters are written into the disturbance expressions:";
    const char* separator = " ";
    for (const auto& c : run.constants) {
      header += separator + c.name + " = " + format_number(c.value);
      separator = ", ";
    }
    header += ".\n";
  }
  if (!run.invalid_status.empty()) {
    out.warning = "run " + std::to_string(index) + " has no scenario to plan (" +
                  run.invalid_status + ": " + run.invalid_message +
                  "); its row records that, and the file below is what the scene generator placed";
    header +=
        "This run was not planned: " + run.invalid_status + " (" + run.invalid_message + ").\n";
  }
  switch (spec.mode) {
    case Mode::kPlan:
      header += "Its row: flatquad-plan " + name + ".yaml --summary plan.json --solver S, with S";
      for (const auto& s : spec.solvers) header += " " + s;
      header += " (the cells s.*; times differ).\n";
      break;
    case Mode::kPlanAndTrack:
      header += "Its row: flatquad-track " + name + ".yaml --solver " + spec.solvers.front() +
                " (plan and controllers; times differ).\n";
      break;
    case Mode::kTrack:
      header += "Its row: the reference planned once from the base (flatquad-campaign scenario " +
                spec.file + " --reference -o reference.yaml; flatquad-plan reference.yaml " +
                "--summary reference.json), then flatquad-track " + name +
                ".yaml --plan reference.json.\n";
      break;
  }
  out.text = comment_lines(header) + with_name(run.scenario_text, name, run.constants);
  return out;
}

ExportedScenario reference_scenario(const CampaignSpec& spec) {
  const ExpressionConstants central = spec.central_constants();
  std::string header = "flatquad-campaign scenario: the reference of campaign " + spec.name + " (" +
                       spec.file + ", hash " + spec.hash +
                       "): its base with set:, planned once; every run tracks this plan.\n";
  if (!central.empty()) {
    header += "The parameters at their central values:";
    const char* separator = " ";
    for (const auto& c : central) {
      header += separator + c.name + " = " + format_number(c.value);
      separator = ", ";
    }
    header += ".\n";
  }
  ExportedScenario out;
  out.text =
      comment_lines(header) + with_name(spec.run_base_text, spec.name + "-reference", central);
  return out;
}

}  // namespace flatquad::cli::campaign
