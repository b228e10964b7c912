// Number output for the CSV and JSON files (the JSON layout is json_output.hpp's).
//
// Numbers are written in the shortest form that reads back to the same double (std::to_chars),
// so files round-trip exactly and are byte-identical across runs. Non-finite values are written
// as "nan", "inf", "-inf" in CSV and as null in JSON.
#pragma once

#include <string>

namespace flatquad::cli {

/// Shortest round-trip decimal form of v ("nan", "inf", "-inf" when not finite).
std::string format_number(double v);
void append_number(std::string& out, double v);
/// Four significant digits, for messages meant to be read ("2.939", "0.01018", "1.2e+05").
std::string format_short(double v);

}  // namespace flatquad::cli
