// Validating YAML accessors; see yaml_view.hpp.
#include "yaml_view.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>

namespace flatquad::cli {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Printable, bounded rendering of user text for messages.
std::string quote(const std::string& s) {
  std::string out;
  const std::size_t limit = 40;
  for (std::size_t i = 0; i < s.size() && i < limit; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (s.size() > limit) out += "...";
  return "'" + out + "'";
}

bool is_quoted(const YAML::Node& n) { return n.Tag() == "!"; }

// Parses a YAML plain scalar as a double. Returns false when it is not a number; sets
// `non_finite` when it is a YAML or C spelling of infinity or NaN (or overflows).
bool parse_double(const std::string& text, double* value, bool* non_finite) {
  *non_finite = false;
  std::string s = text;
  const std::string l = lower(s);
  const std::string body = (!l.empty() && (l[0] == '+' || l[0] == '-')) ? l.substr(1) : l;
  if (body == ".inf" || body == "inf" || body == "infinity" || body == ".nan" || body == "nan") {
    *non_finite = true;
    return true;
  }
  if (s.empty()) return false;
  std::size_t start = (s[0] == '+') ? 1 : 0;
  if (start < s.size() && (s[start] == '+' || s[start] == '-') && start == 1) return false;
  const char* first = s.data() + start;
  const char* last = s.data() + s.size();
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (ptr != last) return false;
  if (ec == std::errc::result_out_of_range) {
    // Underflow to a subnormal or zero is harmless; overflow is not finite.
    bool tiny = false;
    for (const char* p = first; p < last; ++p) {
      if (*p == 'e' || *p == 'E') tiny = p + 1 < last && p[1] == '-';
    }
    if (tiny) {
      *value = 0.0;
      return true;
    }
    *non_finite = true;
    return true;
  }
  if (ec != std::errc()) return false;
  *value = v;
  *non_finite = !std::isfinite(v);
  return true;
}

std::string format_bound(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::size_t edit_distance(const std::string& a_in, const std::string& b_in) {
  const std::string a = lower(a_in), b = lower(b_in);
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t subst = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, subst});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  // A typo: at most a third of the longer word changed (at least 1, at most 3 edits), or one
  // word contains the other ("obstacle" for "obstacles", "order" for "spline_order").
  const std::size_t longest = std::max(word.size(), best.size());
  const std::size_t allowed = std::clamp<std::size_t>(longest / 3, 1, 3);
  if (!best.empty() && best_distance <= allowed) return best;
  for (const auto& c : candidates) {
    const std::string lw = lower(word), lc = lower(c);
    if (lw.size() >= 3 && lc.size() >= 3 &&
        (lc.find(lw) != std::string::npos || lw.find(lc) != std::string::npos)) {
      return c;
    }
  }
  return "";
}

std::string join_alternatives(const std::vector<std::string>& words) {
  std::string s;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i > 0) s += (i + 1 == words.size()) ? " or " : ", ";
    s += words[i];
  }
  return s;
}

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string item_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

// ---- YamlValue ---------------------------------------------------------------------------------

YamlValue::YamlValue(YAML::Node node, std::string path, std::shared_ptr<const std::string> file,
                     YAML::Mark fallback)
    : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)), fallback_(fallback) {}

SourceLocation YamlValue::location() const {
  YAML::Mark m = fallback_;
  if (!is_null() && node_.Mark().line >= 0) m = node_.Mark();
  SourceLocation where{*file_, 0, 0};
  if (m.line >= 0) {
    where.line = m.line + 1;
    where.column = m.column + 1;
  }
  return where;
}

void YamlValue::fail(const std::string& what) const {
  throw InputError(location(), (path_.empty() ? std::string("(top level)") : path_) + ": " + what);
}

void YamlValue::expected(const std::string& expected) const {
  fail("expected " + expected + ", got " + describe());
}

std::string YamlValue::describe() const {
  if (is_null()) return "nothing";
  if (node_.IsSequence()) {
    const std::size_t n = node_.size();
    return n == 0 ? "an empty list"
                  : "a list of " + std::to_string(n) + (n == 1 ? " item" : " items");
  }
  if (node_.IsMap()) return node_.size() == 0 ? "an empty mapping" : "a mapping";
  const std::string& s = node_.Scalar();
  if (is_quoted(node_)) return "the string " + quote(s);
  if (s.size() > 40) return quote(s);
  for (unsigned char c : s) {
    if (c < 0x20 || c >= 0x7f) return quote(s);
  }
  return s;
}

double YamlValue::number() const {
  if (!is_scalar() || is_quoted(node_)) expected("a number");
  double v = 0.0;
  bool non_finite = false;
  if (!parse_double(node_.Scalar(), &v, &non_finite)) expected("a number");
  if (non_finite) expected("a finite number");
  return v;
}

double YamlValue::positive() const {
  const double v = number();
  if (!(v > 0.0)) expected("a number > 0");
  return v;
}

double YamlValue::non_negative() const {
  const double v = number();
  if (!(v >= 0.0)) expected("a number >= 0");
  return v;
}

double YamlValue::number_in(double lo, double hi, const std::string& what) const {
  const double v = number();
  if (!(v >= lo && v <= hi)) {
    expected(what + " in [" + format_bound(lo) + ", " + format_bound(hi) + "]");
  }
  return v;
}

long long YamlValue::integer(long long lo, long long hi) const {
  std::string range;
  if (hi == std::numeric_limits<long long>::max()) {
    range = " >= " + std::to_string(lo);
  } else {
    range = " in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  if (!is_scalar() || is_quoted(node_)) expected("an integer" + range);
  const std::string& s = node_.Scalar();
  const char* first = s.data() + ((!s.empty() && s[0] == '+') ? 1 : 0);
  const char* last = s.data() + s.size();
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || first == last) expected("an integer" + range);
  if (v < lo || v > hi) expected("an integer" + range);
  return v;
}

bool YamlValue::boolean() const {
  if (is_scalar() && !is_quoted(node_)) {
    const std::string s = lower(node_.Scalar());
    if (s == "true" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "no" || s == "off") return false;
  }
  expected("true or false");
}

std::string YamlValue::text() const {
  if (!is_scalar()) expected("a string");
  return node_.Scalar();
}

std::string YamlValue::choice(const std::vector<std::string>& options) const {
  if (is_scalar()) {
    const std::string& s = node_.Scalar();
    for (const auto& o : options) {
      if (s == o) return s;
    }
    const std::string hint = closest_match(s, options);
    if (!hint.empty()) {
      fail("expected " + join_alternatives(options) + ", got " + describe() + " (did you mean '" +
           hint + "'?)");
    }
  }
  expected(join_alternatives(options));
}

Eigen::VectorXd YamlValue::numbers(int n) const {
  const std::string what = "a list of " + std::to_string(n) + " numbers";
  if (!is_sequence()) expected(what);
  if (node_.size() != static_cast<std::size_t>(n)) expected(what);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    YamlValue item(node_[static_cast<std::size_t>(i)],
                   item_path(path_, static_cast<std::size_t>(i)), file_,
                   location_mark_or(node_.Mark()));
    v[i] = item.number();
  }
  return v;
}

std::vector<double> YamlValue::number_list(std::size_t min_size, std::size_t max_size) const {
  std::vector<double> out;
  for (const auto& item : items(min_size, max_size)) out.push_back(item.number());
  return out;
}

std::vector<YamlValue> YamlValue::items(std::size_t min_size, std::size_t max_size) const {
  std::string what = "a list of ";
  if (max_size == std::numeric_limits<std::size_t>::max()) {
    what += "at least " + std::to_string(min_size) + " items";
  } else if (min_size == max_size) {
    what += std::to_string(min_size) + " items";
  } else {
    what += std::to_string(min_size) + " to " + std::to_string(max_size) + " items";
  }
  if (!is_sequence()) expected(what);
  const std::size_t n = node_.size();
  if (n < min_size || n > max_size) expected(what);
  std::vector<YamlValue> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.emplace_back(node_[i], item_path(path_, i), file_, location_mark_or(node_.Mark()));
  }
  return out;
}

YamlMap YamlValue::open_map() const { return YamlMap(*this, {}, true); }

YamlValue YamlValue::item(std::size_t i) const {
  return YamlValue(node_[i], item_path(path_, i), file_, location_mark_or(node_.Mark()));
}

YamlMap YamlValue::map(const std::vector<std::string>& allowed) const {
  return YamlMap(*this, allowed);
}

YAML::Mark YamlValue::location_mark_or(YAML::Mark m) const {
  return (m.line >= 0 && !is_null()) ? m : fallback_;
}

// ---- YamlMap -----------------------------------------------------------------------------------

YamlMap::YamlMap(const YamlValue& self, const std::vector<std::string>& allowed, bool lenient)
    : self_(self) {
  if (!self.is_map()) {
    if (lenient) self.expected("a mapping");
    std::string keys = join_alternatives(allowed);
    if (keys.size() > 80) keys = keys.substr(0, 77) + "...";
    self.expected("a mapping (keys " + keys + ")");
  }
  const YAML::Node& node = self.node();
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key = it->first;
    YAML::Mark key_mark = key.Mark();
    YamlValue key_value(key, self.path(), self.file_ptr(),
                        key_mark.line >= 0 ? key_mark : self.node().Mark());
    if (!key.IsScalar()) key_value.fail("expected keys to be names, got " + key_value.describe());
    const std::string name = key.Scalar();
    const std::string path = child_path(self.path(), name);
    YamlValue child_key(key, path, self.file_ptr(), key_mark);
    if (!lenient && std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      const std::string hint = closest_match(name, allowed);
      if (!hint.empty()) {
        child_key.fail("unknown key; did you mean '" + hint + "'?");
      }
      std::string keys = join_alternatives(allowed);
      child_key.fail("unknown key (expected " + (allowed.empty() ? "no keys" : keys) + ")");
    }
    for (const auto& [seen, value] : entries_) {
      if (seen == name) {
        const SourceLocation first = value.location();
        child_key.fail("duplicate key (first given at line " + std::to_string(first.line) + ")");
      }
    }
    entries_.emplace_back(name, YamlValue(it->second, path, self.file_ptr(),
                                          key_mark.line >= 0 ? key_mark : self.node().Mark()));
  }
}

bool YamlMap::has(const std::string& key) const { return find(key).has_value(); }

std::optional<YamlValue> YamlMap::find(const std::string& key) const {
  for (const auto& [name, value] : entries_) {
    if (name == key) return value;
  }
  return std::nullopt;
}

YamlValue YamlMap::at(const std::string& key) const {
  auto v = find(key);
  if (!v) self_.fail("missing required key '" + key + "'");
  return *v;
}

std::vector<std::string> YamlMap::keys() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.first);
  return out;
}

void YamlMap::exclusive(const std::string& a, const std::string& b) const {
  if (has(a) && has(b)) {
    find(b)->fail("give either '" + a + "' or '" + b + "', not both");
  }
}

}  // namespace flatquad::cli

// ---- documents ---------------------------------------------------------------------------------

namespace flatquad::cli {

std::string read_text_file(const std::string& path, const std::string& what,
                           std::size_t max_bytes) {
  const SourceLocation where{path, 0, 0};
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(where, "cannot open the " + what + ": " + std::strerror(errno));
  }
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      throw InputError(where, "expected a " + what + " of at most " +
                                  std::to_string(max_bytes >> 20) + " MB, got a larger file");
    }
  }
  if (in.bad()) throw InputError(where, "cannot read the " + what);
  return text;
}

void check_text(const std::string& text, const std::string& file) {
  int line = 1, column = 1;
  std::size_t i = 0;
  auto bad = [&](const std::string& why) {
    throw InputError(SourceLocation{file, line, column},
                     "(top level): expected a UTF-8 text file, got " + why + " (byte " +
                         std::to_string(i) + "); is this a binary file?");
  };
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    std::size_t extra = 0;
    if (c == '\n') {
      ++line;
      column = 1;
      ++i;
      continue;
    }
    if (c < 0x80) {
      if (c < 0x20 && c != '\t' && c != '\r') bad(c == 0 ? "a NUL byte" : "a control character");
      if (c == 0x7f) bad("a control character");
    } else if ((c & 0xe0) == 0xc0 && c >= 0xc2) {
      extra = 1;
    } else if ((c & 0xf0) == 0xe0) {
      extra = 2;
    } else if ((c & 0xf8) == 0xf0 && c <= 0xf4) {
      extra = 3;
    } else {
      bad("an invalid UTF-8 byte");
    }
    if (extra > 0 && i + extra >= text.size()) bad("a truncated UTF-8 sequence");
    for (std::size_t k = 1; k <= extra; ++k) {
      if ((static_cast<unsigned char>(text[i + k]) & 0xc0) != 0x80)
        bad("an invalid UTF-8 sequence");
    }
    i += extra + 1;
    ++column;
  }
}

namespace {

// The block-style key path that encloses line `line` (1-based) of `text`, by indentation: good
// enough to say where a syntax error is ("plan.obstacles") when the parser cannot.
std::string enclosing_keys(const std::string& text, int line) {
  std::vector<std::string> lines;
  std::size_t pos = 0;
  while (pos <= text.size() && static_cast<int>(lines.size()) < line) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(pos, end - pos));
    pos = end + 1;
  }
  std::vector<std::string> path;
  std::size_t limit = std::string::npos;  // indentation the next enclosing key must be below
  for (int i = static_cast<int>(lines.size()) - 1; i >= 0; --i) {
    const std::string& l = lines[static_cast<std::size_t>(i)];
    const std::size_t indent = l.find_first_not_of(" \t");
    if (indent == std::string::npos || l[indent] == '#') continue;
    std::size_t key_start = indent;
    if (l[key_start] == '-') {
      key_start = l.find_first_not_of(" \t", key_start + 1);
      if (key_start == std::string::npos) continue;
    }
    const std::size_t colon = l.find(':', key_start);
    const bool is_key = colon != std::string::npos &&
                        (colon + 1 == l.size() || l[colon + 1] == ' ') &&
                        l.find_first_of("{[\"'", key_start) > colon;
    const bool first = i == static_cast<int>(lines.size()) - 1;
    if (first) {
      limit = indent + 1;  // the error line's own key counts
    }
    if (indent < limit && is_key) {
      path.insert(path.begin(), l.substr(key_start, colon - key_start));
      limit = indent;
    } else if (indent < limit) {
      limit = indent;
    }
    if (limit == 0) break;
  }
  std::string out;
  for (const auto& k : path) out += (out.empty() ? "" : ".") + k;
  return out;
}

}  // namespace

YamlValue parse_document(const std::string& text, const std::string& file) {
  check_text(text, file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    SourceLocation where{file, 0, 0};
    if (e.mark.line >= 0) {
      where.line = e.mark.line + 1;
      where.column = e.mark.column + 1;
    }
    const std::string near = where.line > 0 ? enclosing_keys(text, where.line) : "";
    throw InputError(
        where, (near.empty() ? std::string("(top level)") : near) + ": not valid YAML: " + e.msg);
  }
  return YamlValue(root, "", std::make_shared<const std::string>(file), YAML::Mark());
}

}  // namespace flatquad::cli
