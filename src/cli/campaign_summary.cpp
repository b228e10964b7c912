// summary.json; see campaign_summary.hpp.
#include "campaign_summary.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "campaign_runner.hpp"
#include "campaign_stats.hpp"
#include "json_output.hpp"
#include "number_format.hpp"

namespace flatquad::cli::campaign {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Columns by name.
class Columns {
 public:
  explicit Columns(const CsvTable& t) : table_(t) {}
  std::size_t at(const std::string& name) const {
    const auto it = std::find(table_.header.begin(), table_.header.end(), name);
    require(it != table_.header.end(), "runs.csv has no column '" + name + "'");
    return static_cast<std::size_t>(it - table_.header.begin());
  }

 private:
  const CsvTable& table_;
};

double number(const std::string& s) {
  if (s.empty()) return kNaN;
  if (s == "nan") return kNaN;
  if (s == "inf") return std::numeric_limits<double>::infinity();
  if (s == "-inf") return -std::numeric_limits<double>::infinity();
  double v = kNaN;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return kNaN;
  return v;
}

void add_distribution(Json& j, const std::string& key, const std::vector<double>& values) {
  const Distribution1D d = describe(values);
  j[key] = {{"count", static_cast<long long>(d.count)},
            {"mean", d.mean},
            {"std", d.std},
            {"min", d.min},
            {"p50", d.p50},
            {"p90", d.p90},
            {"p95", d.p95},
            {"p99", d.p99},
            {"max", d.max},
            {"cvar95", d.cvar95}};
}

void add_proportion(Json& j, long long k, long long n) {
  j["count"] = k;
  j["rate"] = n > 0 ? static_cast<double>(k) / static_cast<double>(n) : kNaN;
  const Interval w = wilson95(k, n);
  j["wilson95"] = json_numbers({w.lo, w.hi});
}

Json proportion_json(long long k, long long n) {
  Json j = Json::object();
  add_proportion(j, k, n);
  return j;
}

// {"count", "rate", "wilson95", "by_cause": [{"cause", "count", "rate", "wilson95"}]}: the
// failures among `n` trials, by cause (sorted by name).
long long total(const std::map<std::string, long long>& causes) {
  long long n = 0;
  for (const auto& [cause, count] : causes) n += count;
  return n;
}

void add_failures(Json& j, const std::string& key, const std::map<std::string, long long>& causes,
                  long long n) {
  Json failures = proportion_json(total(causes), n);
  Json by_cause = Json::array();
  for (const auto& [cause, count] : causes) {
    Json c = {{"cause", cause}};
    add_proportion(c, count, n);
    by_cause.push_back(std::move(c));
  }
  failures["by_cause"] = std::move(by_cause);
  j[key] = std::move(failures);
}

void add_paired(Json& j, const PairedComparison& c) {
  j["pairs"] = static_cast<long long>(c.pairs);
  j["mean_difference"] = c.mean_difference;
  j["std_difference"] = c.std_difference;
  j["ci95"] = json_numbers({c.ci95.lo, c.ci95.hi});
  j["a_lower"] =
      proportion_json(static_cast<long long>(c.a_lower), static_cast<long long>(c.pairs));
  j["ties"] = static_cast<long long>(c.ties);
}

// What summary_json and summary_text share: the rows grouped per controller and solver.
struct Groups {
  long long rows = 0;
  long long valid = 0;
  std::map<std::string, long long> invalid;
  struct Controller {
    std::string name;
    long long runs = 0;
    std::map<std::string, long long> failures;
    std::vector<long long> good_rows;  // row numbers of the completed runs (ok or collided)
    std::vector<double> rms, max, clearance;
  };
  struct Solver {
    std::string name;
    long long runs = 0;
    long long verified = 0;
    std::map<std::string, long long> failures;
    std::vector<long long> good_rows;  // row numbers of the verified runs
    std::vector<double> cost, horizon, iterations, solves, clearance, seconds;
  };
  std::vector<Controller> controllers;
  std::vector<Solver> solvers;
  std::vector<double> run_seconds;
};

Groups group(const CampaignSpec& spec, const CsvTable& table) {
  const Columns col(table);
  Groups g;
  g.rows = static_cast<long long>(table.rows.size());
  const std::size_t status = col.at("run_status");
  const std::size_t seconds = col.at("run_seconds");
  for (const auto& row : table.rows) {
    g.run_seconds.push_back(number(row[seconds]));
    if (row[status] == kRunOk) {
      ++g.valid;
    } else {
      ++g.invalid[row[status]];
    }
  }
  for (const ControllerKind kind : spec.controllers) {
    Groups::Controller c;
    c.name = to_string(kind);
    const std::size_t st = col.at(c.name + ".status");
    const std::size_t rms = col.at(c.name + ".rms_3d");
    const std::size_t max = col.at(c.name + ".max_3d");
    const std::size_t clear = col.at(c.name + ".clearance");
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      const auto& row = table.rows[r];
      if (row[status] != kRunOk || row[st] == kNoPlan) continue;
      ++c.runs;
      // A collision is a failure of the mission (counted by cause) but the run completed: its
      // errors and clearance belong to the distributions.
      if (row[st] == "ok" || row[st] == "collided") {
        c.good_rows.push_back(static_cast<long long>(r));
        c.rms.push_back(number(row[rms]));
        c.max.push_back(number(row[max]));
        if (!row[clear].empty()) c.clearance.push_back(number(row[clear]));
      }
      if (row[st] != "ok") ++c.failures[row[st]];
    }
    g.controllers.push_back(std::move(c));
  }
  for (const std::string& name : spec.solvers) {
    Groups::Solver s;
    s.name = name;
    const std::size_t st = col.at(name + ".status");
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      const auto& row = table.rows[r];
      if (row[status] != kRunOk) continue;
      ++s.runs;
      s.seconds.push_back(number(row[col.at(name + ".plan_seconds")]));
      if (row[st] == "verified") {
        ++s.verified;
        s.good_rows.push_back(static_cast<long long>(r));
        s.cost.push_back(number(row[col.at(name + ".cost")]));
        s.horizon.push_back(number(row[col.at(name + ".horizon")]));
        s.iterations.push_back(number(row[col.at(name + ".iterations")]));
        s.solves.push_back(number(row[col.at(name + ".solves")]));
        s.clearance.push_back(number(row[col.at(name + ".min_clearance")]));
      } else {
        ++s.failures[row[st]];
      }
    }
    g.solvers.push_back(std::move(s));
  }
  return g;
}

// Values of column `name` at the rows both lists hold (both sorted).
void common_rows(const std::vector<long long>& a_rows, const std::vector<long long>& b_rows,
                 const CsvTable& table, std::size_t a_col, std::size_t b_col,
                 std::vector<double>* a, std::vector<double>* b) {
  std::size_t i = 0, k = 0;
  while (i < a_rows.size() && k < b_rows.size()) {
    if (a_rows[i] < b_rows[k]) {
      ++i;
    } else if (b_rows[k] < a_rows[i]) {
      ++k;
    } else {
      const auto& row = table.rows[static_cast<std::size_t>(a_rows[i])];
      a->push_back(number(row[a_col]));
      b->push_back(number(row[b_col]));
      ++i;
      ++k;
    }
  }
}

// For every pair of groups (a before b in their order), the paired comparison of the column
// `<name><suffix>` over the rows both count as good; `extra` adds keys after a, b and metric.
template <class Group, class Extra>
void add_pairwise(Json& j, const std::string& key, const std::vector<Group>& groups,
                  const CsvTable& table, const Columns& col, const std::string& suffix,
                  const std::string& metric, Extra extra) {
  Json pairs = Json::array();
  for (std::size_t a = 0; a < groups.size(); ++a) {
    for (std::size_t b = a + 1; b < groups.size(); ++b) {
      const Group& ga = groups[a];
      const Group& gb = groups[b];
      std::vector<double> va, vb;
      common_rows(ga.good_rows, gb.good_rows, table, col.at(ga.name + suffix),
                  col.at(gb.name + suffix), &va, &vb);
      Json pair = {{"a", ga.name}, {"b", gb.name}, {"metric", metric}};
      extra(pair, ga, gb, va.size());
      add_paired(pair, compare_paired(va, vb));
      pairs.push_back(std::move(pair));
    }
  }
  j[key] = std::move(pairs);
}

std::string cell(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

std::string summary_json(const CampaignSpec& spec, const CsvTable& table,
                         const std::string& shard) {
  const Groups g = group(spec, table);
  const Columns col(table);
  Json j = {{"format", "flatquad-campaign-summary"},
            {"version", 1},
            {"campaign", spec.name},
            {"hash", spec.hash},
            {"tool_version", tool_version()},
            {"mode", to_string(spec.mode)},
            {"seed", std::to_string(spec.seed)},
            {"campaign_runs", spec.runs}};
  if (!shard.empty()) j["shard"] = shard;
  j["runs"] = g.rows;
  j["definitions"] = {
      {"std", "sample standard deviation (divisor n - 1)"},
      {"quantiles",
       "linear interpolation between order statistics (type 7, numpy's default): h = (n - 1) p"},
      {"cvar95",
       "mean of the worst 5 % of the probability mass (upper tail, fractional weight at its "
       "boundary)"},
      {"wilson95", "Wilson score interval at 95 %, z = 1.959963984540054"},
      {"ci95", "mean of the paired differences +- z s / sqrt(n) (normal approximation)"},
      {"statistics_over",
       "error and cost statistics are over the runs that succeeded; failures are counted apart"}};
  j["valid_runs"] = g.valid;
  add_failures(j, "invalid_runs", g.invalid, g.rows);

  if (spec.plans()) {
    Json planner = Json::array();
    for (const auto& s : g.solvers) {
      Json p = {
          {"solver", s.name}, {"runs", s.runs}, {"verified", proportion_json(s.verified, s.runs)}};
      add_failures(p, "failures", s.failures, s.runs);
      add_distribution(p, "cost", s.cost);
      add_distribution(p, "horizon", s.horizon);
      add_distribution(p, "iterations", s.iterations);
      add_distribution(p, "solves", s.solves);
      add_distribution(p, "min_clearance", s.clearance);
      add_distribution(p, "plan_seconds", s.seconds);
      planner.push_back(std::move(p));
    }
    j["planner"] = std::move(planner);
    add_pairwise(j, "planner_comparisons", g.solvers, table, col, ".cost", "cost",
                 [](Json& w, const Groups::Solver& a, const Groups::Solver& b, std::size_t both) {
                   w["both_verified"] = static_cast<long long>(both);
                   w["only_a_verified"] = a.verified - static_cast<long long>(both);
                   w["only_b_verified"] = b.verified - static_cast<long long>(both);
                 });
  }

  if (spec.tracks()) {
    Json controllers = Json::array();
    for (const auto& c : g.controllers) {
      const long long failed = total(c.failures);
      Json e = {{"name", c.name},
                {"runs", c.runs},
                {"completed", static_cast<long long>(c.good_rows.size())},
                {"ok", c.runs - failed}};
      add_failures(e, "failures", c.failures, c.runs);
      add_distribution(e, "rms_error_3d", c.rms);
      add_distribution(e, "max_error_3d", c.max);
      add_distribution(e, "min_clearance", c.clearance);
      controllers.push_back(std::move(e));
    }
    j["controllers"] = std::move(controllers);
    add_pairwise(j, "comparisons", g.controllers, table, col, ".rms_3d", "rms_error_3d",
                 [](Json&, const Groups::Controller&, const Groups::Controller&, std::size_t) {});
  }
  add_distribution(j, "run_seconds", g.run_seconds);
  return json_text(j);
}

std::string summary_text(const CampaignSpec& spec, const CsvTable& table) {
  const Groups g = group(spec, table);
  std::string out = "flatquad-campaign: " + spec.name + ": " + std::to_string(g.rows) + " runs";
  if (g.rows != g.valid)
    out += ", " + std::to_string(g.rows - g.valid) + " with an invalid scenario";
  out += "\n";
  for (const auto& s : g.solvers) {
    const Distribution1D cost = describe(s.cost), time = describe(s.seconds);
    out += "  " + s.name + ": verified " + std::to_string(s.verified) + "/" +
           std::to_string(s.runs) + ", cost median " + cell(cost.p50) + " p95 " + cell(cost.p95) +
           ", time median " + cell(time.p50) + " s p95 " + cell(time.p95) + " s\n";
  }
  for (const auto& c : g.controllers) {
    const Distribution1D rms = describe(c.rms);
    const long long failed = total(c.failures);
    const long long completed = static_cast<long long>(c.good_rows.size());
    // ok: neither failed nor collided; the statistics are over every completed run
    out += "  " + c.name + ": ok " + std::to_string(c.runs - failed) + "/" +
           std::to_string(c.runs) +
           (completed != c.runs - failed ? " (" + std::to_string(completed) + " completed)" : "") +
           ", rms 3-D error mean " + cell(rms.mean) + " m, p95 " + cell(rms.p95) + " m, CVaR95 " +
           cell(rms.cvar95) + " m\n";
  }
  return out;
}

}  // namespace flatquad::cli::campaign
