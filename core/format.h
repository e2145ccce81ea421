#pragma once
// Numbers in messages: the shortest readable form at a given precision ("0.0205", "1e-09").
#include <charconv>
#include <sstream>
#include <string>
#include <string_view>

namespace habanero::core {

/// The shortest text that reads back as exactly `v` (std::to_chars): for files a program reads
/// again, and for messages about a value just outside a bound (1.0000000000000002 stays so).
inline std::string shortest_number(double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

/// The shortest fixed-notation text that reads back as exactly `v` ("0.0205", never "2.05e-02");
/// `force_decimal` adds ".0" to an integral value so that a real looks like a real ("1.0"), as
/// FSM strings and irace's parameter files write them. Any finite double fits the buffer.
inline std::string shortest_fixed(double v, bool force_decimal = false) {
  char buffer[512];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed);
  if (result.ec != std::errc{}) return "nan";
  std::string text(buffer, result.ptr);
  if (force_decimal && text.find('.') == std::string::npos) text += ".0";
  return text;
}

/// `v` with exactly `decimals` decimals ("3.50"); "nan" if it does not fit.
inline std::string fixed_number(double v, int decimals) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) return "nan";
  return std::string(buffer, r.ptr);
}

/// `v` in %g style with `digits` significant digits ("0.0205", "1e-09"); "nan" if it does not
/// fit.
inline std::string general_number(double v, int digits) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, digits);
  if (r.ec != std::errc()) return "nan";
  return std::string(buffer, r.ptr);
}

/// 16 lower-case hex digits of a 64-bit value (hashes: FNV-1a of model files, journals, data).
inline std::string hex64(unsigned long long v) {
  static const char digits[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) out[static_cast<std::size_t>(i)] = digits[v & 15];
  return out;
}

/// A CSV field (RFC 4180): quoted, with its quotes doubled, when it holds a comma, a quote or a
/// line break; as it is otherwise.
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

/// `v` in %g style with `significant_digits` digits, for messages ("0.0205", "1e-09").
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
