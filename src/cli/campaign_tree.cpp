// Key paths and faithful YAML emission; see campaign_tree.hpp.
#include "campaign_tree.hpp"

#include <cctype>

#include "flatquad/core/error.hpp"

namespace flatquad::cli::campaign {

namespace {

bool key_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

// The text of the first `count` steps of `path`, for messages.
std::string prefix_text(const std::vector<PathStep>& path, std::size_t count) {
  return key_path_text(
      std::vector<PathStep>(path.begin(), path.begin() + static_cast<long>(count)));
}

bool all_scalars(const YAML::Node& n) {
  for (const auto& item : n) {
    if (!item.IsScalar() && !item.IsNull()) return false;
  }
  return true;
}

// A mapping whose values are scalars or lists of scalars (an obstacle, a boundary state).
bool is_flat_map(const YAML::Node& n) {
  for (const auto& kv : n) {
    const YAML::Node& v = kv.second;
    if (v.IsMap()) return false;
    if (v.IsSequence() && !all_scalars(v)) return false;
  }
  return true;
}

void emit_scalar(YAML::Emitter& out, const YAML::Node& node) {
  const std::string& tag = node.Tag();
  if (tag == "!") {
    out << YAML::DoubleQuoted << node.Scalar();
  } else if (tag.empty() || tag == "?") {
    out << node.Scalar();
  } else {
    out << YAML::VerbatimTag(tag) << node.Scalar();
  }
}

}  // namespace

std::vector<PathStep> parse_key_path(const std::string& path, std::string* error) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  const auto fail = [&](const std::string& what) {
    *error = what;
    return std::vector<PathStep>{};
  };
  if (path.empty()) return fail("expected a key path such as vehicle.mass, got nothing");
  while (i < path.size()) {
    std::size_t j = i;
    while (j < path.size() && key_char(path[j])) ++j;
    if (j == i) {
      return fail("expected a key name at character " + std::to_string(i + 1) + " of '" + path +
                  "' (names are letters, digits and '_'; keys are separated by '.', indices "
                  "written [N])");
    }
    steps.push_back({false, path.substr(i, j - i), 0});
    i = j;
    while (i < path.size() && path[i] == '[') {
      std::size_t k = i + 1;
      while (k < path.size() && std::isdigit(static_cast<unsigned char>(path[k])) != 0) ++k;
      if (k == i + 1 || k >= path.size() || path[k] != ']' || k - i - 1 > 9) {
        return fail("expected an index [N] (N a non-negative integer) at character " +
                    std::to_string(i + 1) + " of '" + path + "'");
      }
      steps.push_back(
          {true, "", static_cast<std::size_t>(std::stoul(path.substr(i + 1, k - i - 1)))});
      i = k + 1;
    }
    if (i == path.size()) break;
    if (path[i] != '.') {
      return fail("unexpected '" + std::string(1, path[i]) + "' at character " +
                  std::to_string(i + 1) + " of '" + path + "'");
    }
    ++i;
    if (i == path.size()) return fail("expected a key name after the last '.' of '" + path + "'");
  }
  error->clear();
  return steps;
}

std::vector<PathStep> key_path(const std::string& path) {
  std::string error;
  return parse_key_path(path, &error);
}

std::string key_path_text(const std::vector<PathStep>& steps) {
  std::string s;
  for (const auto& st : steps) {
    if (st.is_index) {
      s += "[" + std::to_string(st.index) + "]";
    } else {
      if (!s.empty()) s += ".";
      s += st.key;
    }
  }
  return s;
}

bool is_path_prefix(const std::vector<PathStep>& prefix, const std::vector<PathStep>& path) {
  if (prefix.size() > path.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    const PathStep& a = prefix[i];
    const PathStep& b = path[i];
    if (a.is_index != b.is_index) return false;
    if (a.is_index ? a.index != b.index : a.key != b.key) return false;
  }
  return true;
}

std::string path_problem(const YAML::Node& root, const std::vector<PathStep>& path) {
  YAML::Node cur = root;  // const walk: copies of handles, nothing inserted
  bool exists = true;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const PathStep& st = path[k];
    const std::string here = k == 0 ? std::string("the top level") : prefix_text(path, k);
    if (st.is_index) {
      if (!exists || !cur.IsDefined() || cur.IsNull()) {
        return here + " does not exist in the base scenario, so [" + std::to_string(st.index) +
               "] cannot index it";
      }
      if (!cur.IsSequence()) {
        return here + " is not a list in the base scenario, so [" + std::to_string(st.index) +
               "] cannot index it";
      }
      if (st.index >= cur.size()) {
        return "index " + std::to_string(st.index) + " is past the end of " + here + " (" +
               std::to_string(cur.size()) + (cur.size() == 1 ? " item" : " items") +
               " in the base scenario)";
      }
      const YAML::Node& c = cur;
      cur.reset(c[st.index]);
    } else {
      if (!exists) continue;  // created: everything below is new
      if (cur.IsDefined() && !cur.IsNull() && !cur.IsMap()) {
        return here + " is " + (cur.IsSequence() ? "a list" : "a scalar") +
               " in the base scenario, so it has no key '" + st.key + "'";
      }
      const YAML::Node& c = cur;
      if (!cur.IsDefined() || cur.IsNull() || !c[st.key]) {
        exists = false;
        continue;
      }
      cur.reset(c[st.key]);
    }
  }
  return "";
}

void set_at_path(YAML::Node& root, const std::vector<PathStep>& path, const YAML::Node& value) {
  const std::string problem = path_problem(root, path);
  require(problem.empty(), key_path_text(path) + ": " + problem);
  require(!path.empty(), "an empty key path");
  YAML::Node cur;
  cur.reset(root);
  for (std::size_t k = 0; k < path.size(); ++k) {
    const PathStep& st = path[k];
    const bool last = k + 1 == path.size();
    if (st.is_index) {
      if (last) {
        cur[st.index] = value;
      } else {
        YAML::Node next = cur[st.index];
        cur.reset(next);
      }
      continue;
    }
    if (!cur.IsMap()) cur = YAML::Node(YAML::NodeType::Map);  // null or new: becomes a mapping
    if (last) {
      cur[st.key] = value;
    } else {
      const YAML::Node& c = cur;
      if (!c[st.key] || c[st.key].IsNull()) cur[st.key] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[st.key];
      cur.reset(next);
    }
  }
}

YAML::Node find_at_path(const YAML::Node& root, const std::vector<PathStep>& path) {
  YAML::Node cur = root;
  for (const PathStep& st : path) {
    const YAML::Node& c = cur;
    if (st.is_index) {
      if (!cur.IsSequence() || st.index >= cur.size()) return YAML::Node(YAML::NodeType::Undefined);
      cur.reset(c[st.index]);
    } else {
      if (!cur.IsMap() || !c[st.key]) return YAML::Node(YAML::NodeType::Undefined);
      cur.reset(c[st.key]);
    }
  }
  return cur;
}

YAML::Node plain_scalar(const std::string& text) { return YAML::Node(text); }

void emit_node(YAML::Emitter& out, const YAML::Node& node, bool flow) {
  if (!node.IsDefined() || node.IsNull()) {
    out << YAML::Null;
    return;
  }
  if (node.IsScalar()) {
    emit_scalar(out, node);
    return;
  }
  if (node.IsSequence()) {
    const bool seq_flow = flow || all_scalars(node);
    if (seq_flow) out << YAML::Flow;
    out << YAML::BeginSeq;
    for (const auto& item : node) {
      emit_node(out, item, seq_flow || (item.IsMap() && is_flat_map(item)));
    }
    out << YAML::EndSeq;
    return;
  }
  if (flow) out << YAML::Flow;
  out << YAML::BeginMap;
  for (const auto& kv : node) {
    out << YAML::Key;
    emit_node(out, kv.first, flow);
    out << YAML::Value;
    emit_node(out, kv.second, flow);
  }
  out << YAML::EndMap;
}

std::string emit_yaml(const YAML::Node& node) {
  YAML::Emitter out;
  emit_node(out, node, false);
  require(out.good(), std::string("cannot write YAML: ") + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace flatquad::cli::campaign
