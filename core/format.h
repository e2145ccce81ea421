#pragma once
// Numbers in messages: the shortest readable form at a given precision ("0.0205", "1e-09").
#include <sstream>
#include <string>

namespace habanero::core {

inline std::string format_number(double v, int significant_digits = 10) {
  std::ostringstream s;
  s.precision(significant_digits);
  s << v;
  return s.str();
}

}  // namespace habanero::core
