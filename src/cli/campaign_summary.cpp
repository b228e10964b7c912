// summary.json; see campaign_summary.hpp.
#include "campaign_summary.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>

#include "campaign_runner.hpp"
#include "campaign_stats.hpp"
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

void write_distribution(JsonWriter& j, const std::string& key, const std::vector<double>& values) {
  const Distribution1D d = describe(values);
  j.key(key).begin_object();
  j.key("count").value(static_cast<long long>(d.count));
  j.key("mean").value(d.mean);
  j.key("std").value(d.std);
  j.key("min").value(d.min);
  j.key("p50").value(d.p50);
  j.key("p90").value(d.p90);
  j.key("p95").value(d.p95);
  j.key("p99").value(d.p99);
  j.key("max").value(d.max);
  j.key("cvar95").value(d.cvar95);
  j.end_object();
}

void write_proportion(JsonWriter& j, long long k, long long n) {
  j.key("count").value(k);
  j.key("rate").value(n > 0 ? static_cast<double>(k) / static_cast<double>(n) : kNaN);
  const Interval w = wilson95(k, n);
  j.key("wilson95").numbers({w.lo, w.hi});
}

// {"count", "rate", "wilson95", "by_cause": [{"cause", "count", "rate", "wilson95"}]}: the
// failures among `n` trials, by cause (sorted by name).
void write_failures(JsonWriter& j, const std::string& key,
                    const std::map<std::string, long long>& causes, long long n) {
  long long total = 0;
  for (const auto& [cause, count] : causes) total += count;
  j.key(key).begin_object();
  write_proportion(j, total, n);
  j.key("by_cause").begin_array();
  for (const auto& [cause, count] : causes) {
    j.begin_object();
    j.key("cause").value(cause);
    write_proportion(j, count, n);
    j.end_object();
  }
  j.end_array();
  j.end_object();
}

void write_paired(JsonWriter& j, const PairedComparison& c) {
  j.key("pairs").value(static_cast<long long>(c.pairs));
  j.key("mean_difference").value(c.mean_difference);
  j.key("std_difference").value(c.std_difference);
  j.key("ci95").numbers({c.ci95.lo, c.ci95.hi});
  j.key("a_lower").begin_object();
  write_proportion(j, static_cast<long long>(c.a_lower), static_cast<long long>(c.pairs));
  j.end_object();
  j.key("ties").value(static_cast<long long>(c.ties));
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
void write_pairwise(JsonWriter& j, const std::string& key, const std::vector<Group>& groups,
                    const CsvTable& table, const Columns& col, const std::string& suffix,
                    const std::string& metric, Extra extra) {
  j.key(key).begin_array();
  for (std::size_t a = 0; a < groups.size(); ++a) {
    for (std::size_t b = a + 1; b < groups.size(); ++b) {
      const Group& ga = groups[a];
      const Group& gb = groups[b];
      std::vector<double> va, vb;
      common_rows(ga.good_rows, gb.good_rows, table, col.at(ga.name + suffix),
                  col.at(gb.name + suffix), &va, &vb);
      j.begin_object();
      j.key("a").value(ga.name);
      j.key("b").value(gb.name);
      j.key("metric").value(metric);
      extra(j, ga, gb, va.size());
      write_paired(j, compare_paired(va, vb));
      j.end_object();
    }
  }
  j.end_array();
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
  JsonWriter j;
  j.begin_object();
  j.key("format").value("flatquad-campaign-summary");
  j.key("version").value(1);
  j.key("campaign").value(spec.name);
  j.key("hash").value(spec.hash);
  j.key("tool_version").value(tool_version());
  j.key("mode").value(to_string(spec.mode));
  j.key("seed").value(std::to_string(spec.seed));
  j.key("campaign_runs").value(spec.runs);
  if (!shard.empty()) j.key("shard").value(shard);
  j.key("runs").value(g.rows);
  j.key("definitions").begin_object();
  j.key("std").value("sample standard deviation (divisor n - 1)");
  j.key("quantiles")
      .value(
          "linear interpolation between order statistics (type 7, numpy's "
          "default): h = (n - 1) p");
  j.key("cvar95").value(
      "mean of the worst 5 % of the probability mass (upper tail, fractional "
      "weight at its boundary)");
  j.key("wilson95").value("Wilson score interval at 95 %, z = 1.959963984540054");
  j.key("ci95").value("mean of the paired differences +- z s / sqrt(n) (normal approximation)");
  j.key("statistics_over")
      .value(
          "error and cost statistics are over the runs that succeeded; "
          "failures are counted apart");
  j.end_object();
  j.key("valid_runs").value(g.valid);
  write_failures(j, "invalid_runs", g.invalid, g.rows);

  if (spec.plans()) {
    j.key("planner").begin_array();
    for (const auto& s : g.solvers) {
      j.begin_object();
      j.key("solver").value(s.name);
      j.key("runs").value(s.runs);
      j.key("verified").begin_object();
      write_proportion(j, s.verified, s.runs);
      j.end_object();
      write_failures(j, "failures", s.failures, s.runs);
      write_distribution(j, "cost", s.cost);
      write_distribution(j, "horizon", s.horizon);
      write_distribution(j, "iterations", s.iterations);
      write_distribution(j, "solves", s.solves);
      write_distribution(j, "min_clearance", s.clearance);
      write_distribution(j, "plan_seconds", s.seconds);
      j.end_object();
    }
    j.end_array();
    write_pairwise(
        j, "planner_comparisons", g.solvers, table, col, ".cost", "cost",
        [](JsonWriter& w, const Groups::Solver& a, const Groups::Solver& b, std::size_t both) {
          w.key("both_verified").value(static_cast<long long>(both));
          w.key("only_a_verified").value(a.verified - static_cast<long long>(both));
          w.key("only_b_verified").value(b.verified - static_cast<long long>(both));
        });
  }

  if (spec.tracks()) {
    j.key("controllers").begin_array();
    for (const auto& c : g.controllers) {
      j.begin_object();
      j.key("name").value(c.name);
      j.key("runs").value(c.runs);
      j.key("completed").value(static_cast<long long>(c.good_rows.size()));
      j.key("ok").value(c.runs -
                        std::accumulate(c.failures.begin(), c.failures.end(), 0LL,
                                        [](long long s, const auto& f) { return s + f.second; }));
      write_failures(j, "failures", c.failures, c.runs);
      write_distribution(j, "rms_error_3d", c.rms);
      write_distribution(j, "max_error_3d", c.max);
      write_distribution(j, "min_clearance", c.clearance);
      j.end_object();
    }
    j.end_array();
    write_pairwise(
        j, "comparisons", g.controllers, table, col, ".rms_3d", "rms_error_3d",
        [](JsonWriter&, const Groups::Controller&, const Groups::Controller&, std::size_t) {});
  }
  write_distribution(j, "run_seconds", g.run_seconds);
  j.end_object();
  return j.str();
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
    out += "  " + c.name + ": ok " + std::to_string(c.good_rows.size()) + "/" +
           std::to_string(c.runs) + ", rms 3-D error mean " + cell(rms.mean) + " m, p95 " +
           cell(rms.p95) + " m, CVaR95 " + cell(rms.cvar95) + " m\n";
  }
  return out;
}

}  // namespace flatquad::cli::campaign
