#pragma once
// Error messages quote the input (a key, a file name, a value): InputError's contract
// (include/jamflow/input_error.hpp) is one line whatever they quote. The scene and campaign
// readers pass their messages through one_line().
#include <string>

namespace jamflow::config {

/// `s` with every control character escaped (\n, \r, \t, else \xHH): one line.
inline std::string one_line(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
    } else if (c == '\n' || c == '\r' || c == '\t') {
      out += c == '\n' ? "\\n" : c == '\r' ? "\\r" : "\\t";
    } else {
      const char* hex = "0123456789abcdef";
      out += {'\\', 'x', hex[u >> 4], hex[u & 0xf]};
    }
  }
  return out;
}

}  // namespace jamflow::config
