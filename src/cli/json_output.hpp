// The JSON the tools write (plan.json, summary.json, the campaign's files): documents are built as
// nlohmann::ordered_json values (keys keep their insertion order) and written by json_text(),
// which keeps the files' format: two-space indentation, one member or element per line, arrays of
// numbers on one line, numbers in the shortest form that reads back to the same double
// (format_number), non-finite numbers as null, a newline at the end.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flatquad::cli {

using Json = nlohmann::ordered_json;

/// The document as the tools write it (see the header comment).
std::string json_text(const Json& document);

/// A JSON array of numbers (written on one line by json_text).
template <class Numbers>
Json json_numbers(const Numbers& values) {
  Json a = Json::array();
  for (const double v : values) a.push_back(v);
  return a;
}
inline Json json_numbers(std::initializer_list<double> values) {
  return json_numbers(std::vector<double>(values));
}

/// JSON string literal with escapes (", \, control characters; other bytes as they are).
std::string json_quote(const std::string& s);

}  // namespace flatquad::cli
