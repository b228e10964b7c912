// Number and JSON text output for the CSV and summary files.
//
// Numbers are written in the shortest form that reads back to the same double (std::to_chars),
// so files round-trip exactly and are byte-identical across runs. Non-finite values are written
// as "nan", "inf", "-inf" in CSV and as null in JSON.
#pragma once

#include <string>
#include <vector>

namespace flatquad::cli {

/// Shortest round-trip decimal form of v ("nan", "inf", "-inf" when not finite).
std::string format_number(double v);
void append_number(std::string& out, double v);
/// Four significant digits, for messages meant to be read ("2.939", "0.01018", "1.2e+05").
std::string format_short(double v);

/// A minimal pretty-printing JSON writer: objects and arrays nest; numbers round-trip.
class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  /// The key of the next value (inside an object).
  JsonWriter& key(const std::string& k);
  JsonWriter& value(double v);  ///< null when not finite
  JsonWriter& value(long long v);
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(const std::string& v);
  JsonWriter& value(const char* v) { return value(std::string(v)); }
  JsonWriter& null();
  /// An array of numbers on one line.
  JsonWriter& numbers(const std::vector<double>& values);

  const std::string& str() const { return out_; }

 private:
  void before_value();
  void newline();

  std::string out_;
  struct Level {
    bool array = false;
    int count = 0;
  };
  std::vector<Level> stack_;
  bool after_key_ = false;
};

/// JSON string literal with escapes.
std::string json_quote(const std::string& s);

}  // namespace flatquad::cli
