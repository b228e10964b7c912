// The base scenario of a campaign as a YAML tree (yaml-cpp): key paths such as
// `plan.goal.position[1]`, values set at them, and the tree written back as text for the
// scenario loader (docs/campaign.md, "Key paths").
//
// A key path is a dot-separated list of mapping keys, each optionally followed by sequence
// indices: `vehicle.mass`, `plan.obstacles[3].center[0]`. Setting a value creates missing
// mapping keys (the scenario loader then decides whether the key is allowed); a sequence index
// must exist in the base.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace flatquad::cli::campaign {

/// One step of a key path: a mapping key, or a sequence index.
struct PathStep {
  bool is_index = false;
  std::string key;
  std::size_t index = 0;
};

/// Parses a key path. Returns the steps, or an empty vector and the problem in `*error`.
std::vector<PathStep> parse_key_path(const std::string& path, std::string* error);

/// parse_key_path() for a path known to be valid, or text from a message: empty when `path` is
/// not a key path.
std::vector<PathStep> key_path(const std::string& path);

/// The canonical text of a parsed path ("plan.goal.position[1]").
std::string key_path_text(const std::vector<PathStep>& steps);

/// True when `prefix` is `path` or leads to it (compares whole steps).
bool is_path_prefix(const std::vector<PathStep>& prefix, const std::vector<PathStep>& path);

/// Why `path` cannot be set in `root`, or "" when it can: an index into something that is not
/// a sequence or past its end, a key below a scalar or a sequence.
std::string path_problem(const YAML::Node& root, const std::vector<PathStep>& path);

/// Sets `value` at `path` in `root` (a mapping), creating missing mapping keys. Throws
/// flatquad::Error with path_problem() when the path cannot be set.
void set_at_path(YAML::Node& root, const std::vector<PathStep>& path, const YAML::Node& value);

/// The node at `path` if it exists (an undefined node otherwise).
YAML::Node find_at_path(const YAML::Node& root, const std::vector<PathStep>& path);

/// A plain scalar node holding `text` (a number written by format_number, a name).
YAML::Node plain_scalar(const std::string& text);

/// YAML text of `node` that the scenario loader reads back to the same tree: scalars quoted in
/// the source (tag "!") stay quoted (a quoted "0.5" is a string, not a number), others are
/// written plain wherever YAML allows. Lists of scalars and mappings inside lists are written
/// in flow style. Deterministic: the same tree gives the same bytes.
std::string emit_yaml(const YAML::Node& node);

/// Emits `node` into an emitter that is already inside a document (for nesting a tree under a
/// key of a larger document); same rules as emit_yaml().
void emit_node(YAML::Emitter& out, const YAML::Node& node, bool flow = false);

}  // namespace flatquad::cli::campaign
