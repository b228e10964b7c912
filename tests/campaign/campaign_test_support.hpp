// What the flatquad-campaign tests share: running the executable, campaign files over the short
// test scenario, and the outputs without their timings (the `*_seconds` columns and keys, the
// only parts that may differ between two runs of one campaign).
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "campaign_output.hpp"
#include "campaign_tree.hpp"
#include "run_command.hpp"

namespace flatquad::testing {

inline std::string campaign_exe() { return FLATQUAD_CAMPAIGN_EXE; }

inline std::string short_scenario() {
  return (std::filesystem::path(FLATQUAD_CAMPAIGN_TEST_DIR) / "short-track.yaml").string();
}

/// Runs flatquad-campaign with `args` in `dir` (captured output staged in dir/capture).
inline CommandResult campaign(const std::filesystem::path& dir, std::vector<std::string> args) {
  std::filesystem::create_directories(dir / "capture");
  args.insert(args.begin(), campaign_exe());
  return run_command(args, dir, dir / "capture");
}

/// The index of column `name` of a runs.csv table (a test failure, and past the end, if absent).
inline std::size_t column(const cli::campaign::CsvTable& t, const std::string& name) {
  const auto it = std::find(t.header.begin(), t.header.end(), name);
  EXPECT_NE(it, t.header.end()) << name;
  return static_cast<std::size_t>(it - t.header.begin());
}

/// A column or key of timings: its name ends in "_seconds".
inline bool is_timing_key(const std::string& k) {
  return k.size() >= 8 && k.compare(k.size() - 8, 8, "_seconds") == 0;
}

/// runs.csv without the columns whose names end in "_seconds", one line per row.
inline std::string csv_without_timings(const std::filesystem::path& file) {
  const auto table = cli::campaign::parse_csv(read_file(file), file.string());
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < table.header.size(); ++i) {
    const std::string& h = table.header[i];
    if (!is_timing_key(h)) keep.push_back(i);
  }
  const auto pick = [&](const std::vector<std::string>& row) {
    std::vector<std::string> out;
    for (std::size_t i : keep) out.push_back(row[i]);
    return out;
  };
  std::string out = cli::campaign::csv_line(pick(table.header));
  for (const auto& row : table.rows) out += cli::campaign::csv_line(pick(row));
  return out;
}

/// A copy of a parsed JSON (YAML) tree without the mapping keys that end in "_seconds".
inline YAML::Node without_timing_keys(const YAML::Node& n) {
  if (n.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& kv : n) {
      if (!is_timing_key(kv.first.Scalar()))
        out[kv.first.Scalar()] = without_timing_keys(kv.second);
    }
    return out;
  }
  if (n.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& item : n) out.push_back(without_timing_keys(item));
    return out;
  }
  return YAML::Clone(n);
}

/// summary.json without the keys ending in "_seconds", as canonical text (JSON is YAML: parsed
/// by yaml-cpp, written by the campaign's emitter).
inline std::string summary_without_timings(const std::filesystem::path& file) {
  return cli::campaign::emit_yaml(without_timing_keys(YAML::Load(read_file(file))));
}

}  // namespace flatquad::testing
