#pragma once
// Numbers in messages: the shortest readable form at a given precision ("0.0205", "1e-09").
#include <sstream>
#include <string>
#include <string_view>

namespace habanero::core {

inline std::string format_number(double v, int significant_digits = 10) {
  std::ostringstream s;
  s.precision(significant_digits);
  s << v;
  return s.str();
}

/// Text from a user's file as a message shows it, on one line: control characters (a newline,
/// a tab, a NUL) as C escapes (\n, \t, \x00); at most `limit` bytes, then "...".
inline std::string printable(std::string_view text, std::size_t limit = 200) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < limit; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      static const char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (text.size() > limit) out += "...";
  return out;
}

}  // namespace habanero::core
