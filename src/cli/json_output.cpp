// json_text(): the tools' JSON layout over nlohmann::ordered_json; see json_output.hpp.
#include "json_output.hpp"

#include <cmath>

#include "number_format.hpp"

namespace flatquad::cli {
namespace {

bool is_scalar_array(const Json& a) {
  for (const Json& e : a) {
    if (e.is_structured()) return false;
  }
  return true;
}

void newline(std::string& out, int depth) {
  out += '\n';
  out.append(2 * static_cast<std::size_t>(depth), ' ');
}

void write(std::string& out, const Json& v, int depth) {
  switch (v.type()) {
    case Json::value_t::object: {
      if (v.empty()) {
        out += "{}";
        return;
      }
      out += '{';
      bool first = true;
      for (const auto& [key, member] : v.items()) {
        if (!first) out += ',';
        first = false;
        newline(out, depth + 1);
        out += json_quote(key);
        out += ": ";
        write(out, member, depth + 1);
      }
      newline(out, depth);
      out += '}';
      return;
    }
    case Json::value_t::array: {
      if (v.empty()) {
        out += "[]";
        return;
      }
      out += '[';
      if (is_scalar_array(v)) {  // numbers (and the odd null) on one line
        for (std::size_t i = 0; i < v.size(); ++i) {
          if (i > 0) out += ", ";
          write(out, v[i], depth);
        }
      } else {
        for (std::size_t i = 0; i < v.size(); ++i) {
          if (i > 0) out += ',';
          newline(out, depth + 1);
          write(out, v[i], depth + 1);
        }
        newline(out, depth);
      }
      out += ']';
      return;
    }
    case Json::value_t::number_float: {
      const double x = v.get<double>();
      if (std::isfinite(x)) {
        append_number(out, x);
      } else {
        out += "null";
      }
      return;
    }
    case Json::value_t::number_integer:
      out += std::to_string(v.get<long long>());
      return;
    case Json::value_t::number_unsigned:
      out += std::to_string(v.get<unsigned long long>());
      return;
    case Json::value_t::boolean:
      out += v.get<bool>() ? "true" : "false";
      return;
    case Json::value_t::string:
      out += json_quote(v.get_ref<const std::string&>());
      return;
    case Json::value_t::null:
    case Json::value_t::discarded:
    case Json::value_t::binary:
      out += "null";
      return;
  }
}

}  // namespace

std::string json_text(const Json& document) {
  std::string out;
  write(out, document, 0);
  out += '\n';
  return out;
}

std::string json_quote(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          static const char* hex = "0123456789abcdef";
          out += "\\u00";
          out += hex[c >> 4];
          out += hex[c & 15];
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

}  // namespace flatquad::cli
