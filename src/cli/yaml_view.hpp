// A validating view of a parsed YAML document: every value knows its key path ("plan.spline.order")
// and its place in the file, and every accessor either returns a checked value or throws an
// InputError that says where, which key, what was expected and what came.
//
// Mappings are opened with the list of keys they allow; an unknown key is an error with a
// "did you mean" hint (edit distance), a duplicate key is an error, a missing required key is an
// error at the mapping. Numbers must be finite; integers must be written as integers.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "input_error.hpp"

namespace flatquad::cli {

/// Levenshtein distance between a and b, ignoring ASCII case.
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The candidate closest to `word` when it is close enough to be a likely typo, else "".
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

/// "a, b or c".
std::string join_alternatives(const std::vector<std::string>& words);

class YamlMap;

class YamlValue {
 public:
  /// `fallback` is where to point when the node itself has no usable mark (null values, missing
  /// keys): the key or the enclosing mapping.
  YamlValue(YAML::Node node, std::string path, std::shared_ptr<const std::string> file,
            YAML::Mark fallback);

  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  const std::shared_ptr<const std::string>& file_ptr() const { return file_; }
  SourceLocation location() const;

  bool is_null() const { return !node_.IsDefined() || node_.IsNull(); }
  bool is_scalar() const { return node_.IsScalar(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_map() const { return node_.IsMap(); }

  /// Throws InputError "<location>: <path>: <what>".
  [[noreturn]] void fail(const std::string& what) const;
  /// Throws InputError "<location>: <path>: expected <expected>, got <describe()>".
  [[noreturn]] void expected(const std::string& expected) const;
  /// What the value is, for messages: "3", "the string 'abc'", "a list of 2 items", "a mapping",
  /// "nothing".
  std::string describe() const;

  /// A finite number. YAML's .inf/.nan (and inf, nan) are rejected as non-finite.
  double number() const;
  double positive() const;      ///< finite and > 0
  double non_negative() const;  ///< finite and >= 0
  /// Finite and in [lo, hi]; `what` names the quantity for the message, e.g. "an angle in deg".
  double number_in(double lo, double hi, const std::string& what = "a number") const;
  /// An integer literal in [lo, hi].
  long long integer(long long lo, long long hi) const;
  bool boolean() const;
  /// Any scalar, as written (strings, numbers).
  std::string text() const;
  /// One of `options` (with a "did you mean" hint when close to one of them).
  std::string choice(const std::vector<std::string>& options) const;
  /// A list of exactly `n` finite numbers.
  Eigen::VectorXd numbers(int n) const;
  /// A list of numbers whose length is in [min_size, max_size].
  std::vector<double> number_list(std::size_t min_size, std::size_t max_size) const;
  /// Item i of a list (which must exist), for messages about one element.
  YamlValue item(std::size_t i) const;
  /// The items of a list whose length is in [min_size, max_size].
  std::vector<YamlValue> items(std::size_t min_size, std::size_t max_size) const;
  /// This value as a mapping that allows exactly `allowed` keys.
  YamlMap map(const std::vector<std::string>& allowed) const;
  /// This value as a mapping that accepts any keys (for reading our own output files, whose
  /// later versions may add keys).
  YamlMap open_map() const;

 private:
  YAML::Mark location_mark_or(YAML::Mark m) const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const std::string> file_;
  YAML::Mark fallback_;
};

class YamlMap {
 public:
  /// `lenient`: accept keys not in `allowed`.
  YamlMap(const YamlValue& self, const std::vector<std::string>& allowed, bool lenient = false);

  const YamlValue& self() const { return self_; }
  bool has(const std::string& key) const;
  /// A required key; missing means InputError "<map location>: <path>: missing required key 'k'".
  YamlValue at(const std::string& key) const;
  std::optional<YamlValue> find(const std::string& key) const;
  /// The keys present, in file order.
  std::vector<std::string> keys() const;
  /// Fails if both keys are present ("give either a or b, not both").
  void exclusive(const std::string& a, const std::string& b) const;

 private:
  YamlValue self_;
  std::vector<std::pair<std::string, YamlValue>> entries_;
};

/// Reads a whole text file of at most `max_bytes`; `what` names the kind of file in messages
/// ("scenario file", "plan file"). Throws InputError when it cannot be read, is too large or is
/// not text (see check_text).
std::string read_text_file(const std::string& path, const std::string& what, std::size_t max_bytes);

/// Rejects text that is not plausible UTF-8 (NUL bytes, invalid sequences, other control
/// characters) with the line and column of the first bad byte.
void check_text(const std::string& text, const std::string& file);

/// Parses YAML (or JSON) text; yaml-cpp's exceptions become InputError with their position. The
/// root value has the empty path.
YamlValue parse_document(const std::string& text, const std::string& file);

/// Child path helpers: "plan" + "spline" = "plan.spline"; "plan.obstacles" + 2 =
/// "plan.obstacles[2]".
std::string child_path(const std::string& parent, const std::string& key);
std::string item_path(const std::string& parent, std::size_t index);

}  // namespace flatquad::cli
