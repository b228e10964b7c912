// The campaign loader; see campaign_spec.hpp and docs/campaign.md.
#include "campaign_spec.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "flatquad/simulation/disturbance_expression.hpp"
#include "number_format.hpp"
#include "yaml_view.hpp"

#ifndef FLATQUAD_VERSION
#define FLATQUAD_VERSION "unknown"
#endif

namespace flatquad::cli::campaign {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxCampaignBytes = 4u << 20;
constexpr std::size_t kMaxChoices = 100000;
constexpr std::size_t kMaxEntries = 10000;
constexpr int kMaxSceneObstacles = 1000;  // the scenario loader's limit on plan.obstacles

const std::vector<std::string> kTopKeys{"name",   "description", "base",    "mode",
                                        "runs",   "seed",        "solvers", "set",
                                        "sample", "parameters",  "scene",   "resolved"};

// Keys whose values name the columns of runs.csv: set them, never sample them.
const std::vector<std::pair<std::string, std::string>> kUnsampled{
    {"track.controllers", "the controllers name the columns of runs.csv; choose them with set:"},
    {"plan.solver.name", "the solvers name the columns of runs.csv; list them under solvers:"}};

std::uint64_t parse_seed(const YamlValue& v) {
  const std::string what = "an integer in [0, 18446744073709551615]";
  if (!v.is_scalar() || v.node().Tag() == "!") v.expected(what);
  const std::string& s = v.node().Scalar();
  std::uint64_t seed = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), seed);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty()) v.expected(what);
  return seed;
}

// A distribution mapping: exactly one of uniform, normal, lognormal, choice (+ truncate).
Distribution load_distribution(const YamlValue& v, std::vector<ScalarValue>* choices,
                               bool allow_choice) {
  const YamlMap m = v.map({"uniform", "normal", "lognormal", "choice", "truncate"});
  std::vector<std::string> kinds;
  for (const char* k : {"uniform", "normal", "lognormal", "choice"}) {
    if (m.has(k)) kinds.emplace_back(k);
  }
  if (kinds.size() != 1) {
    v.fail(kinds.empty()
               ? "expected a distribution: one of {uniform: [lo, hi]}, {normal: {mean, std}}, "
                 "{lognormal: {mu, sigma}} or {choice: [...]}"
               : "expected one distribution, got " + join_alternatives(kinds));
  }
  Distribution d;
  const std::string kind = kinds.front();
  const YamlValue body = m.at(kind);
  if (kind == "uniform") {
    d.kind = Distribution::Kind::kUniform;
    const Eigen::VectorXd r = body.numbers(2);
    d.a = r[0];
    d.b = r[1];
    if (!(d.b >= d.a)) {
      body.item(1).expected("an upper bound >= the lower bound " + format_number(d.a) +
                            " (uniform: [lo, hi])");
    }
  } else if (kind == "normal" || kind == "lognormal") {
    const bool normal = kind == "normal";
    d.kind = normal ? Distribution::Kind::kNormal : Distribution::Kind::kLognormal;
    const YamlMap p = normal ? body.map({"mean", "std"}) : body.map({"mu", "sigma"});
    d.a = p.at(normal ? "mean" : "mu").number();
    const YamlValue spread = p.at(normal ? "std" : "sigma");
    d.b = spread.number();
    if (!(d.b >= 0.0)) {
      spread.expected(std::string(normal ? "a standard deviation" : "a sigma (of log x)") +
                      " >= 0");
    }
  } else {
    if (!allow_choice) {
      body.fail(
          "a parameter of the disturbance expressions must be a number: expected uniform, "
          "normal or lognormal, got choice");
    }
    d.kind = Distribution::Kind::kChoice;
    const std::vector<YamlValue> items = body.items(1, kMaxChoices);
    for (const YamlValue& item : items) {
      if (!item.is_scalar()) item.expected("a scalar (a number or a string) as a choice item");
      choices->push_back({item.node().Scalar(), item.node().Tag() == "!"});
    }
    d.choices = items.size();
  }
  if (auto t = m.find("truncate")) {
    if (d.kind != Distribution::Kind::kNormal && d.kind != Distribution::Kind::kLognormal) {
      t->fail("truncate applies to normal and lognormal only");
    }
    const Eigen::VectorXd r = t->numbers(2);
    d.truncated = true;
    d.lo = r[0];
    d.hi = r[1];
    if (!(d.hi >= d.lo)) {
      t->item(1).expected("an upper bound >= the lower bound " + format_number(d.lo) +
                          " (truncate: [lo, hi])");
    }
    if (d.kind == Distribution::Kind::kLognormal && !(d.lo >= 0.0)) {
      t->item(0).expected("a lower bound >= 0 (a lognormal value is positive)");
    }
    if (d.kind == Distribution::Kind::kLognormal && !(d.hi > 0.0)) {
      t->item(1).expected("an upper bound > 0 (a lognormal value is positive)");
    }
    if (!(d.truncated_mass() > 0.0)) {
      t->fail("the interval [" + format_number(d.lo) + ", " + format_number(d.hi) +
              "] has probability 0 (in double precision) under the " + kind + " distribution");
    }
  }
  return d;
}

std::array<double, 3> load_point(const YamlValue& v, int n) {
  const Eigen::VectorXd p = v.numbers(n);
  std::array<double, 3> out{0, 0, 0};
  for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = p[i];
  return out;
}

// min/max pairs of n numbers with max >= min per component.
void load_box(const YamlValue& v, int n, std::array<double, 3>* lo, std::array<double, 3>* hi,
              bool positive) {
  const YamlMap m = v.map({"min", "max"});
  *lo = load_point(m.at("min"), n);
  const YamlValue max = m.at("max");
  *hi = load_point(max, n);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (positive && !((*lo)[k] > 0.0)) {
      m.at("min").item(k).expected("a size > 0 [m]");
    }
    if (!((*hi)[k] >= (*lo)[k])) {
      max.item(k).expected("a maximum >= min = " + format_number((*lo)[k]) + " (inverted bounds)");
    }
  }
}

SceneSpec load_scene(const YamlValue& v) {
  const YamlValue kind_value = v.open_map().at("kind");
  const std::string kind = kind_value.choice({"random_forest", "random_boxes"});
  SceneSpec s;
  const bool forest = kind == "random_forest";
  s.kind = forest ? SceneSpec::Kind::kRandomForest : SceneSpec::Kind::kRandomBoxes;
  const YamlMap m = forest ? v.map({"kind", "count", "radius", "area", "height", "exponents",
                                    "min_gap", "keep_out", "max_attempts"})
                           : v.map({"kind", "count", "size", "area", "exponent", "min_gap",
                                    "keep_out", "max_attempts"});
  s.count = static_cast<int>(m.at("count").integer(0, kMaxSceneObstacles));
  s.max_attempts = 1000LL * std::max(s.count, 1);
  if (auto a = m.find("max_attempts")) s.max_attempts = a->integer(1, 1000000000LL);
  load_box(m.at("area"), forest ? 2 : 3, &s.area_min, &s.area_max, false);
  if (auto g = m.find("min_gap")) s.min_gap = g->non_negative();
  if (auto k = m.find("keep_out")) s.keep_out = k->non_negative();
  if (forest) {
    const YamlValue r = m.at("radius");
    const Eigen::VectorXd rr = r.numbers(2);
    if (!(rr[0] > 0.0)) r.item(0).expected("a radius > 0 [m]");
    if (!(rr[1] >= rr[0])) r.item(1).expected("a maximum radius >= " + format_number(rr[0]));
    s.radius_min = rr[0];
    s.radius_max = rr[1];
    if (auto h = m.find("height")) s.height = h->positive();
    if (auto e = m.find("exponents")) {
      s.exponents = load_point(*e, 3);
      for (std::size_t i = 0; i < 3; ++i) {
        if (!(s.exponents[i] >= 2.0 && s.exponents[i] <= 100.0)) {
          e->item(i).expected("an exponent in [2, 100]");
        }
      }
    }
  } else {
    load_box(m.at("size"), 3, &s.size_min, &s.size_max, true);
    if (auto e = m.find("exponent")) s.exponent = e->number_in(2.0, 100.0, "an exponent");
  }
  return s;
}

std::string hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// The key path an InputError of the scenario loader names (empty for "(top level)").
std::vector<PathStep> error_path(const InputError& e) {
  const std::string rest = e.message();
  const std::string path = rest.substr(0, rest.find(": "));
  if (path == "(top level)") return {};
  return key_path(path);
}

struct Located {
  std::vector<PathStep> steps;
  SourceLocation where;
  std::string label;  // "sample.vehicle.mass"
};

// The entry whose key path is closest to the path of the loader's error (one is a prefix of the
// other; the longest such entry), or nullptr.
const Located* responsible(const std::vector<Located>& entries, const std::vector<PathStep>& path) {
  const Located* best = nullptr;
  for (const auto& e : entries) {
    if (is_path_prefix(e.steps, path) || (!path.empty() && is_path_prefix(path, e.steps))) {
      if (!best || e.steps.size() > best->steps.size()) best = &e;
    }
  }
  return best;
}

// Where an error of the loader on an inline base points in the campaign file: the deepest node
// of `base` on the error's path.
SourceLocation inline_location(const YamlValue& base, const std::vector<PathStep>& path) {
  YAML::Node cur = base.node();
  YAML::Mark mark = cur.Mark();
  for (const PathStep& st : path) {
    YAML::Node next;
    const YAML::Node& c = cur;
    if (st.is_index) {
      if (!cur.IsSequence() || st.index >= cur.size()) break;
      next.reset(c[st.index]);
    } else {
      if (!cur.IsMap() || !c[st.key]) break;
      next.reset(c[st.key]);
    }
    cur.reset(next);
    if (cur.Mark().line >= 0) mark = cur.Mark();
  }
  SourceLocation where{base.file(), 0, 0};
  if (mark.line >= 0) {
    where.line = mark.line + 1;
    where.column = mark.column + 1;
  }
  return where;
}

}  // namespace

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::kTrack:
      return "track";
    case Mode::kPlan:
      return "plan";
    case Mode::kPlanAndTrack:
      return "plan_and_track";
  }
  return "track";
}

YAML::Node ScalarValue::node() const {
  YAML::Node n(text);
  if (quoted) n.SetTag("!");
  return n;
}

const char* tool_version() { return FLATQUAD_VERSION; }

LoadOptions CampaignSpec::load_options() const {
  LoadOptions o;
  o.require_plan = true;  // every mode plans (mode track: the reference, once)
  o.require_track = tracks();
  o.require_flat_method = tracks();
  return o;
}

ExpressionConstants CampaignSpec::central_constants() const {
  ExpressionConstants c;
  for (const auto& p : parameters) c.push_back({p.name, p.distribution.central()});
  return c;
}

CampaignSpec load_campaign_text(const std::string& text, const std::string& file,
                                const CampaignOverrides& overrides) {
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) {
    throw InputError(SourceLocation{file, 1, 1},
                     "(top level): expected a campaign (a mapping with keys base, mode, runs, "
                     "sample, ...), got an empty file");
  }
  check_text(text, file);
  const YamlValue root = parse_document(text, file);
  if (!root.is_map())
    root.expected("a campaign (a mapping with keys base, mode, runs, sample, ...)");
  const YamlMap m = root.map(kTopKeys);

  CampaignSpec spec;
  spec.file = file;
  spec.name = m.has("name") ? m.at("name").text() : fs::path(file).stem().string();
  if (auto d = m.find("description")) spec.description = d->text();
  const std::string mode = m.at("mode").choice({"track", "plan", "plan_and_track"});
  spec.mode = mode == "track" ? Mode::kTrack : (mode == "plan" ? Mode::kPlan : Mode::kPlanAndTrack);
  spec.runs = m.at("runs").integer(1, kMaxRuns);
  if (overrides.runs) spec.runs = *overrides.runs;
  if (auto s = m.find("seed")) spec.seed = parse_seed(*s);
  if (overrides.seed) spec.seed = *overrides.seed;

  // ---- parameters (needed to check the base: its expressions may use them) -------------------
  if (auto p = m.find("parameters")) {
    if (!spec.tracks()) {
      p->fail(
          "parameters are constants of the disturbance expressions, and mode plan does not "
          "track (use mode track or plan_and_track)");
    }
    const YamlMap pm = p->open_map();
    if (pm.keys().size() > kMaxEntries) p->fail("too many parameters");
    for (const std::string& name : pm.keys()) {
      const YamlValue v = pm.at(name);
      const std::string problem = constant_name_problem(name);
      if (!problem.empty()) v.fail("invalid parameter name: " + problem);
      std::vector<ScalarValue> unused;
      ParameterEntry e;
      e.name = name;
      e.distribution = load_distribution(v, &unused, false);
      e.where = v.location();
      spec.parameters.push_back(e);
    }
  }

  // ---- the base scenario ----------------------------------------------------------------------
  const YamlValue base = m.at("base");
  LoadOptions load = spec.load_options();
  load.disturbance_constants = spec.central_constants();
  YAML::Node base_tree;
  if (base.is_scalar()) {
    const fs::path dir = fs::path(file).parent_path();
    const fs::path p =
        fs::path(base.text()).is_absolute() ? fs::path(base.text()) : dir / base.text();
    spec.base_label = p.lexically_normal().string();
    std::string base_file_text;
    try {
      base_file_text = read_text_file(spec.base_label, "base scenario file", kMaxScenarioBytes);
    } catch (const InputError& e) {
      base.fail("cannot read the base scenario '" + spec.base_label + "': " + e.message());
    }
    // Errors in the base file name the base file, line and column.
    (void)load_scenario_text(base_file_text, spec.base_label, load);
    base_tree = parse_document(base_file_text, spec.base_label).node();
  } else if (base.is_map()) {
    spec.base_label = file + " (inline base)";
    base_tree = base.node();
    try {
      (void)load_scenario_text(emit_yaml(base_tree), spec.base_label, load);
    } catch (const InputError& e) {
      throw InputError(inline_location(base, error_path(e)), "base." + e.message());
    }
  } else {
    base.expected("a scenario file name or an inline scenario (a mapping)");
  }
  spec.base_text = emit_yaml(base_tree);
  YAML::Node run_base = YAML::Load(spec.base_text);

  std::vector<Located> located;  // set and sample entries, for the load check's messages

  // ---- set --------------------------------------------------------------------------------------
  if (auto s = m.find("set")) {
    const YamlMap sm = s->open_map();
    for (const std::string& key : sm.keys()) {
      const YamlValue v = sm.at(key);
      std::string error;
      SetEntry e;
      e.steps = parse_key_path(key, &error);
      if (!error.empty()) v.fail("invalid key path: " + error);
      e.path = key_path_text(e.steps);
      const std::string problem = path_problem(run_base, e.steps);
      if (!problem.empty()) v.fail("unknown key path: " + problem);
      e.value_yaml = emit_yaml(v.node());
      e.where = v.location();
      set_at_path(run_base, e.steps, YAML::Load(e.value_yaml));
      located.push_back({e.steps, e.where, "set." + e.path});
      spec.set.push_back(e);
    }
  }
  spec.run_base_text = emit_yaml(run_base);

  // ---- solvers ------------------------------------------------------------------------------
  if (auto sv = m.find("solvers")) {
    if (!spec.plans()) {
      sv->fail(
          "mode track plans the reference once with plan.solver.name; solvers: is for "
          "modes plan and plan_and_track");
    }
    for (const auto& item : sv->items(1, spec.mode == Mode::kPlanAndTrack ? 1 : 2)) {
      const std::string name = item.choice({"ipopt", "nlopt"});
      if (std::find(spec.solvers.begin(), spec.solvers.end(), name) != spec.solvers.end()) {
        item.fail("duplicate solver '" + name + "'");
      }
      spec.solvers.push_back(name);
    }
  }

  // ---- scene ----------------------------------------------------------------------------------
  std::optional<YamlValue> scene_value = m.find("scene");
  if (scene_value) {
    if (!spec.plans()) {
      scene_value->fail(
          "mode track plans the reference once; a random scene needs mode plan or "
          "plan_and_track");
    }
    spec.scene = load_scene(*scene_value);
  }

  // ---- sample ---------------------------------------------------------------------------------
  if (auto s = m.find("sample")) {
    const YamlMap sm = s->open_map();
    if (sm.keys().size() > kMaxEntries) s->fail("too many sampled keys");
    for (const std::string& key : sm.keys()) {
      const YamlValue v = sm.at(key);
      std::string error;
      SampleEntry e;
      e.steps = parse_key_path(key, &error);
      if (!error.empty()) v.fail("invalid key path: " + error);
      e.path = key_path_text(e.steps);
      const std::string problem = path_problem(run_base, e.steps);
      if (!problem.empty()) v.fail("unknown key path: " + problem);
      const std::vector<PathStep> plan_root = key_path("plan"), track_root = key_path("track");
      if (spec.mode == Mode::kTrack && is_path_prefix(plan_root, e.steps)) {
        v.fail(
            "mode track plans the reference once, from the base; sampling a plan key needs "
            "mode plan_and_track");
      }
      if (spec.mode == Mode::kPlan && is_path_prefix(track_root, e.steps)) {
        v.fail(
            "mode plan does not track; sampling a track key needs mode track or "
            "plan_and_track");
      }
      for (const auto& [forbidden, why] : kUnsampled) {
        const std::vector<PathStep> f = key_path(forbidden);
        if (is_path_prefix(f, e.steps) || is_path_prefix(e.steps, f)) v.fail("not sampled: " + why);
      }
      if (spec.scene) {
        const std::vector<PathStep> obstacles = key_path("plan.obstacles");
        if (is_path_prefix(obstacles, e.steps) || is_path_prefix(e.steps, obstacles)) {
          v.fail("the scene generator writes plan.obstacles (scene:); do not sample it as well");
        }
      }
      for (const auto& other : spec.sample) {
        if (is_path_prefix(other.steps, e.steps) || is_path_prefix(e.steps, other.steps)) {
          v.fail("overlaps the sampled key '" + other.path + "' (one lies inside the other)");
        }
      }
      e.distribution = load_distribution(v, &e.choices, true);
      e.where = v.location();
      located.push_back({e.steps, e.where, "sample." + e.path});
      spec.sample.push_back(std::move(e));
    }
  }

  const std::vector<PathStep> noise_seed = key_path("track.plant.noise.seed");
  spec.draw_noise_seed = spec.tracks();
  for (const auto& l : located) {
    if (is_path_prefix(l.steps, noise_seed)) spec.draw_noise_seed = false;
  }

  // ---- the load check: the base with every sampled key at a typical value -------------------
  // One load with every key at its central value (choice: item 0), then one per further choice
  // item, so that a key path or a value the scenario loader refuses is found now, not in run 1.
  {
    const auto check = [&](std::size_t varied, std::size_t item) {
      YAML::Node tree = YAML::Load(spec.run_base_text);
      std::vector<std::string> values;
      for (std::size_t k = 0; k < spec.sample.size(); ++k) {
        const SampleEntry& e = spec.sample[k];
        YAML::Node value;
        if (e.distribution.kind == Distribution::Kind::kChoice) {
          const ScalarValue& c = e.choices[k == varied ? item : 0];
          value = c.node();
          values.push_back(c.text);
        } else {
          values.push_back(format_number(e.distribution.central()));
          value = plain_scalar(values.back());
        }
        set_at_path(tree, e.steps, value);
      }
      if (spec.scene)
        set_at_path(tree, key_path("plan.obstacles"), YAML::Node(YAML::NodeType::Sequence));
      try {
        (void)load_scenario_text(emit_yaml(tree), spec.base_label, load);
      } catch (const InputError& err) {
        const std::vector<PathStep> path = error_path(err);
        const Located* who = responsible(located, path);
        if (!who) {
          throw InputError(base.location(),
                           "base: with set: and sample: applied (sampled keys at their central "
                           "values) the scenario is invalid: " +
                               err.message());
        }
        const std::string loader = err.message();
        if (loader.find(": unknown key") != std::string::npos && is_path_prefix(path, who->steps)) {
          throw InputError(who->where, who->label + ": unknown key path: " + loader);
        }
        std::string with;
        for (std::size_t k = 0; k < spec.sample.size(); ++k) {
          if ("sample." + spec.sample[k].path == who->label) {
            const bool choice = spec.sample[k].distribution.kind == Distribution::Kind::kChoice;
            with = " with " + spec.sample[k].path + " = " + values[k] +
                   (choice ? " (a choice item)" : " (the distribution's central value)");
          }
        }
        throw InputError(who->where,
                         who->label + ":" + with + " the scenario is invalid: " + loader);
      }
    };
    check(spec.sample.size(), 0);
    for (std::size_t k = 0; k < spec.sample.size(); ++k) {
      for (std::size_t j = 1; j < spec.sample[k].choices.size(); ++j) check(k, j);
    }
  }

  // The controllers of the runs and the default solver: the base's after set: (sampling them
  // is refused above).
  {
    const Scenario s = load_scenario_text(spec.run_base_text, spec.base_label, load);
    if (spec.tracks()) spec.controllers = s.track.controllers;
    if (spec.plans() && spec.solvers.empty()) spec.solvers.push_back(s.problem.solver.name);
  }

  // ---- the resolved campaign and its hash -----------------------------------------------------
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << spec.name;
  if (!spec.description.empty())
    out << YAML::Key << "description" << YAML::Value << spec.description;
  out << YAML::Key << "mode" << YAML::Value << to_string(spec.mode);
  out << YAML::Key << "runs" << YAML::Value << std::to_string(spec.runs);
  out << YAML::Key << "seed" << YAML::Value << std::to_string(spec.seed);
  if (spec.plans()) {
    out << YAML::Key << "solvers" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& s : spec.solvers) out << s;
    out << YAML::EndSeq;
  }
  out << YAML::Key << "base" << YAML::Value;
  emit_node(out, base_tree);
  for (const char* key : {"set", "sample", "parameters", "scene"}) {
    if (auto v = m.find(key)) {
      out << YAML::Key << key << YAML::Value;
      emit_node(out, v->node());
    }
  }
  out << YAML::EndMap;
  if (!out.good())
    root.fail(std::string("cannot write the resolved campaign: ") + out.GetLastError());
  const std::string body = std::string(out.c_str()) + "\n";
  spec.hash = hex16(fnv1a64(std::string("flatquad-campaign ") + tool_version() + "\n" + body));
  spec.resolved_yaml = "# flatquad-campaign " + std::string(tool_version()) +
                       ": the campaign as run (base inline, --runs/--seed applied)\n" + body +
                       "resolved: {tool_version: \"" + tool_version() + "\", hash: \"" + spec.hash +
                       "\"}\n";
  return spec;
}

CampaignSpec load_campaign_file(const std::string& path, const CampaignOverrides& overrides) {
  const std::string text = read_text_file(path, "campaign file", kMaxCampaignBytes);
  return load_campaign_text(text, path, overrides);
}

std::string recorded_hash(const std::string& text, const std::string& file) {
  const YamlValue root = parse_document(text, file);
  if (!root.is_map()) return "";
  const YamlMap m = root.open_map();
  const auto r = m.find("resolved");
  if (!r || !r->is_map()) return "";
  const auto h = r->open_map().find("hash");
  return h && h->is_scalar() ? h->text() : "";
}

}  // namespace flatquad::cli::campaign
