#pragma once
// Numbers in the reports of `gap` and `report`: JSON has no NaN, a Markdown table says NA (R's
// notation for a missing value).
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "core/format.h"

namespace habanero::app {

/// `v`, or null when it is not finite.
inline nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

/// `v` to `digits` significant digits, or "NA" when it is not finite.
inline std::string table_number(double v, int digits = 4) {
  return std::isfinite(v) ? core::format_number(v, digits) : std::string("NA");
}

}  // namespace habanero::app
