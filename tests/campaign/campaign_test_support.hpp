// What the flatquad-campaign tests share: running the executable, campaign files over the short
// test scenario, and the outputs without their timings (the `*_seconds` columns and keys, the
// only parts that may differ between two runs of one campaign).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "campaign_output.hpp"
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

/// runs.csv without the columns whose names end in "_seconds", one line per row.
inline std::string csv_without_timings(const std::filesystem::path& file) {
  const auto table = cli::campaign::parse_csv(read_file(file), file.string());
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < table.header.size(); ++i) {
    const std::string& h = table.header[i];
    if (h.size() < 8 || h.compare(h.size() - 8, 8, "_seconds") != 0) keep.push_back(i);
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

inline void drop_timing_keys(nlohmann::json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      const std::string& k = it.key();
      if (k.size() >= 8 && k.compare(k.size() - 8, 8, "_seconds") == 0) {
        it = j.erase(it);
      } else {
        drop_timing_keys(*it);
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& v : j) drop_timing_keys(v);
  }
}

/// summary.json without the keys ending in "_seconds", as compact JSON text.
inline std::string summary_without_timings(const std::filesystem::path& file) {
  nlohmann::json j = nlohmann::json::parse(read_file(file));
  drop_timing_keys(j);
  return j.dump();
}

}  // namespace flatquad::testing
