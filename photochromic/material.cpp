#include "core/format.h"
#include "photochromic/material.h"

#include <cmath>
#include <sstream>

namespace habanero::photochromic {

namespace {

// Admissible ranges, shared by the file loader and validate() so the two cannot disagree.
core::Range rate_range() { return core::Range::positive(); }
core::Range fraction_range() { return core::Range::between(0.0, 1.0); }
core::Range reflectance_range() { return {0.0, 1.0, true, false}; }
core::Range open_unit_range() { return {0.0, 1.0, true, true}; }

}  // namespace

double arrhenius_factor(double activation_energy, double reference_temperature,
                        double temperature) {
  return std::exp(-activation_energy / kGasConstant *
                  (1.0 / temperature - 1.0 / reference_temperature));
}

double PhotochromicMaterial::share(Population p) const {
  return p == Population::kFast ? fast_share : 1.0 - fast_share;
}

double PhotochromicMaterial::fading_rate(Population p, double kelvin) const {
  const bool fast = p == Population::kFast;
  const double reference = fast ? fast_fading_rate : slow_fading_rate;
  if (!arrhenius) return reference;
  return reference * arrhenius_factor(fast ? fast_activation_energy : slow_activation_energy,
                                      reference_temperature, kelvin);
}

std::vector<std::string> PhotochromicMaterial::validate() const {
  std::vector<std::string> problems;
  auto check = [&](const char* field, double value, const core::Range& range) {
    if (!range.contains(value))
      problems.push_back(std::string(field) + " = " + core::format_number(value) + ": " + range.describe());
  };
  check("colouring_per_irradiance", colouring_per_irradiance, core::Range::non_negative());
  check("fast_share", fast_share, fraction_range());
  check("fast_fading_rate", fast_fading_rate, rate_range());
  check("slow_fading_rate", slow_fading_rate, rate_range());
  if (fast_fading_rate < slow_fading_rate) {
    problems.push_back("fast_fading_rate = " + core::format_number(fast_fading_rate) +
                       ": must be >= slow_fading_rate (" + core::format_number(slow_fading_rate) + ")");
  }
  check("fast_activation_energy", fast_activation_energy, core::Range::non_negative());
  check("slow_activation_energy", slow_activation_energy, core::Range::non_negative());
  check("reference_temperature", reference_temperature, core::Range::positive());
  check("temperature", temperature, core::Range::positive());
  check("fatigue_per_conversion", fatigue_per_conversion, fraction_range());
  const char* white[] = {"white_reflectance.r", "white_reflectance.g", "white_reflectance.b"};
  const char* density[] = {"coloured_density.r", "coloured_density.g", "coloured_density.b"};
  for (int c = 0; c < 3; ++c) {
    check(white[c], white_reflectance[c], reflectance_range());
    // Detection is defined on the green channel, so green must darken.
    check(density[c], coloured_density[c],
          c == 1 ? core::Range::positive() : core::Range::non_negative());
  }
  check("detection_green_drop", detection_green_drop, open_unit_range());
  return problems;
}

PhotochromicMaterial load_photochromic_material(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("material");
  PhotochromicMaterial m;
  m.name = root.text("name", "");

  // Physical ranges of the file (docs/models.md): wide enough for any calibration, narrow
  // enough to catch a unit mistake. k_uv = 0 is a floor that never colours (a control
  // surface); the bound is the calibration's (10^4 m^2/J: a floor that saturates under 0.1 mJ/m^2).
  m.colouring_per_irradiance = root.child("colouring").number(
      "per_irradiance", Range::between(0, 1e4).usual(0.01, 20));

  auto fading = root.child("fading");
  m.fast_share = fading.number("fast_share", fraction_range());
  // Fading rates: a trail that fades within 1 ms (1000 /s) or lasts longer than a day
  // (1e-5 /s) is outside any photochromic floor; usually seconds to an hour.
  const Range rates = Range{0.0, 1000.0, true, false}.usual(1e-4, 10);
  m.fast_fading_rate = fading.number("fast_rate", rates);
  m.slow_fading_rate = fading.number("slow_rate", rates);
  if (fading.valid() && fading.has("fast_rate") && fading.has("slow_rate") &&
      m.fast_fading_rate < m.slow_fading_rate) {
    fading.attribute_error("fast_rate",
                           "must be >= slow_rate (" + core::format_number(m.slow_fading_rate) + ")");
  }

  // Optional: absent means rates independent of temperature. Present means enabled unless
  // enabled="false", which lets a file document values without using them.
  if (auto arrhenius = root.optional_child("arrhenius")) {
    m.arrhenius = arrhenius->flag("enabled", true);
    // J/mol: thermal fading of spiro-compounds, 50-120 kJ/mol; chemistry rarely exceeds
    // 500 kJ/mol. Kelvin: a lab, usually 250-350 K.
    const Range energy = Range::between(0, 1e6).usual(1e4, 2e5);
    const Range kelvin = Range::between(1, 1000).usual(250, 350);
    m.fast_activation_energy = arrhenius->number("fast_activation_energy", energy);
    m.slow_activation_energy = arrhenius->number("slow_activation_energy", energy);
    m.reference_temperature = arrhenius->number("reference_temperature", kelvin);
    m.temperature = arrhenius->number("temperature", kelvin);
  }

  if (auto fatigue = root.optional_child("fatigue")) {
    m.fatigue_per_conversion = fatigue->number("per_conversion", fraction_range());
  }

  auto appearance = root.child("appearance");
  auto white = appearance.child("white");
  auto density = appearance.child("density");
  const char* channel[] = {"r", "g", "b"};
  for (int c = 0; c < 3; ++c) {
    m.white_reflectance[c] = white.number(channel[c], reflectance_range());
    m.coloured_density[c] =
        density.number(channel[c], (c == 1 ? Range{0.0, 20.0, true, false} : Range::between(0, 20))
                                       .usual(0, 3));
  }

  m.detection_green_drop = root.child("detection").number("green_drop", open_unit_range());
  reader.finish();
  return m;
}

}  // namespace habanero::photochromic
