// Finished campaign outputs; see campaign_results.hpp.
#include "campaign_results.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>

#include "atomic_file.hpp"
#include "campaign_summary.hpp"

#ifndef FLATQUAD_PLOT_CAMPAIGN_SOURCE
#define FLATQUAD_PLOT_CAMPAIGN_SOURCE ""
#endif

extern char** environ;

namespace flatquad::cli::campaign {

namespace fs = std::filesystem;

void sort_by_run(CsvTable* table) {
  std::stable_sort(table->rows.begin(), table->rows.end(),
                   [](const std::vector<std::string>& a, const std::vector<std::string>& b) {
                     return std::stoll(a[0]) < std::stoll(b[0]);
                   });
}

void write_results(const std::string& dir, const CampaignSpec& spec, const CsvTable& table,
                   CampaignState state) {
  std::string csv = csv_line(table.header);
  for (const auto& row : table.rows) csv += csv_line(row);
  const fs::path d(dir);
  write_file_atomically((d / "runs.csv").string(), csv);
  const std::string shard = state.shard_count > 1 ? std::to_string(state.shard_index) + "/" +
                                                        std::to_string(state.shard_count)
                                                  : "";
  write_file_atomically((d / "summary.json").string(), summary_json(spec, table, shard));
  write_file_atomically((d / "campaign.yaml").string(), spec.resolved_yaml);
  state.status = "complete";
  state.runs_done = static_cast<long long>(table.rows.size());
  write_file_atomically((d / "state.json").string(), state_json(state));
}

std::string draw_plots(const std::string& dir) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("FLATQUAD_PLOT_CAMPAIGN")) candidates.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back((exe.parent_path() / ".." / "share" / "flatquad" / "plot_campaign.py")
                             .lexically_normal()
                             .string());
  }
  if (std::string(FLATQUAD_PLOT_CAMPAIGN_SOURCE).size() > 0) {
    candidates.emplace_back(FLATQUAD_PLOT_CAMPAIGN_SOURCE);
  }
  std::string script;
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c, ec)) {
      script = c;
      break;
    }
  }
  if (script.empty()) return "scripts/plot_campaign.py not found (set FLATQUAD_PLOT_CAMPAIGN)";
  // Debian's interpreter first (its numpy and matplotlib), as scripts/main.sh does.
  std::string python = "python3";
  if (const char* env = std::getenv("FLATQUAD_PYTHON")) {
    python = env;
  } else if (fs::exists("/usr/bin/python3", ec)) {
    python = "/usr/bin/python3";
  }
  const std::vector<std::string> args{python, script, dir};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawnp(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    return "cannot start " + python;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return "cannot wait for " + python;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return script + " failed (exit status " +
           std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)) + ")";
  }
  return "";
}

}  // namespace flatquad::cli::campaign
