// Merging shards; see campaign_merge.hpp.
#include "campaign_merge.hpp"

#include <filesystem>
#include <map>

#include "campaign_results.hpp"
#include "campaign_runner.hpp"
#include "yaml_view.hpp"

namespace flatquad::cli::campaign {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxRunsCsvBytes = std::size_t{1} << 34;  // 16 GiB

InputError merge_error(const std::string& what) { return InputError({"merge", 0, 0}, what); }

std::string range_text(long long a, long long b) {  // [a, b)
  return b - a == 1 ? "run " + std::to_string(a)
                    : "runs " + std::to_string(a) + "-" + std::to_string(b - 1);
}

}  // namespace

MergedCampaign merge_shards(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw merge_error("expected at least one shard directory");
  MergedCampaign merged;
  std::string first_hash;
  std::map<long long, std::string> owner;  // run -> directory
  std::vector<CampaignState> states;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const fs::path d(dirs[k]);
    const std::string campaign_path = (d / "campaign.yaml").string();
    const std::string state_path = (d / "state.json").string();
    const std::string runs_path = (d / "runs.csv").string();
    std::error_code ec;
    if (!fs::is_directory(d, ec)) throw merge_error("'" + dirs[k] + "' is not a directory");
    for (const auto& p : {campaign_path, state_path, runs_path}) {
      if (!fs::exists(p, ec)) {
        throw merge_error("'" + dirs[k] + "' is not a campaign directory (no " +
                          fs::path(p).filename().string() + ")");
      }
    }
    const std::string text = read_text_file(campaign_path, "campaign file", 4u << 20);
    const std::string hash = recorded_hash(text, campaign_path);
    const CampaignState state = read_state(state_path);
    if (hash.empty() || hash != state.hash) {
      throw merge_error(campaign_path + ": no campaign hash, or not the one of " + state_path);
    }
    if (k == 0) {
      first_hash = hash;
      merged.spec = load_campaign_text(text, campaign_path);
      if (merged.spec.hash != hash) {
        throw merge_error(campaign_path + ": the recorded hash " + hash +
                          " is not the hash of its content, " + merged.spec.hash +
                          " (the file was edited, or written by a version other than "
                          "flatquad-campaign " +
                          tool_version() + ")");
      }
    } else if (hash != first_hash) {
      throw merge_error("shards of different campaigns: '" + dirs[0] + "' has campaign hash " +
                        first_hash + ", '" + dirs[k] + "' has " + hash);
    }
    states.push_back(state);
    const std::string runs_text = read_text_file(runs_path, "runs file", kMaxRunsCsvBytes);
    CsvTable t = parse_csv(runs_text, runs_path);
    if (k == 0) merged.table.header = run_columns(merged.spec);
    if (t.header != merged.table.header) {
      throw merge_error(runs_path + ": its columns are not this campaign's");
    }
    for (auto& row : t.rows) {
      long long run = -1;
      try {
        run = std::stoll(row[0]);
      } catch (const std::exception&) {
      }
      if (run < 0 || run >= merged.spec.runs) {
        throw merge_error(runs_path + ": bad run index '" + row[0] + "'");
      }
      const auto [it, inserted] = owner.emplace(run, dirs[k]);
      if (!inserted) {
        throw merge_error("overlapping shards: run " + std::to_string(run) + " is in '" +
                          it->second + "' and in '" + dirs[k] + "'");
      }
      merged.table.rows.push_back(std::move(row));
    }
  }
  // Every run exactly once: list the gaps.
  std::string missing;
  int gaps = 0;
  long long expect = 0;
  const auto note_gap = [&](long long a, long long b) {
    if (++gaps <= 5) missing += (missing.empty() ? "" : ", ") + range_text(a, b);
  };
  for (const auto& [run, dir] : owner) {
    if (run > expect) note_gap(expect, run);
    expect = run + 1;
  }
  if (expect < merged.spec.runs) note_gap(expect, merged.spec.runs);
  if (gaps > 0) {
    std::string unfinished;
    for (std::size_t k = 0; k < states.size(); ++k) {
      if (states[k].status != "complete") {
        unfinished +=
            (unfinished.empty() ? "" : ", ") + ("'" + dirs[k] + "' is " + states[k].status);
      }
    }
    throw merge_error("missing runs: " + missing + (gaps > 5 ? " and more" : "") + " (of " +
                      std::to_string(merged.spec.runs) + "; " +
                      (unfinished.empty()
                           ? "is a shard directory missing?"
                           : "unfinished shards: " + unfinished + ", finish them with --resume") +
                      ")");
  }
  sort_by_run(&merged.table);
  return merged;
}

}  // namespace flatquad::cli::campaign
