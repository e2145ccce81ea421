#include "optics/camera_scene.h"

#include <cmath>
#include <optional>
#include <stdexcept>

namespace habanero::optics {

Rgb led_emission(BlobColour colour) {
  switch (colour) {
    case BlobColour::kRed:
      return {1.0f, 0.0f, 0.0f};
    case BlobColour::kGreen:
      return {0.0f, 1.0f, 0.0f};
    case BlobColour::kBlue:
      return {0.0f, 0.0f, 1.0f};
    case BlobColour::kCyan:
      return {0.0f, 1.0f, 1.0f};
    case BlobColour::kYellow:
      return {1.0f, 1.0f, 0.0f};
    case BlobColour::kMagenta:
      return {1.0f, 0.0f, 1.0f};
  }
  return {};
}

void FunctionFloor::reflectance(std::span<const Eigen::Vector2d> points,
                                std::span<Rgb> out) const {
  for (std::size_t k = 0; k < points.size(); ++k) out[k] = f_(points[k]);
}

PhotochromicFloor::PhotochromicFloor(const photochromic::PhotochromicField& field,
                                     std::function<double(const Eigen::Vector2d&)> grey)
    : field_(field), grey_(std::move(grey)) {
  const auto& material = field.material();
  white_ = material.white_reflectance;
  log_factor_ = -2.0 * std::log(10.0) * material.coloured_density;
}

void PhotochromicFloor::reflectance(std::span<const Eigen::Vector2d> points,
                                    std::span<Rgb> out) const {
  // A floor that never received UV is white everywhere: skip the cell look-ups entirely.
  const bool any_colour = field_.touched_cells() > 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double grey = grey_ ? grey_(points[k]) : 1.0;
    double x = 0.0;
    if (any_colour && grey > 0.0) {
      if (const auto cell = field_.cell_at(points[k])) x = field_.coloured_fraction(*cell, time_);
    }
    if (x > 0.0) {
      out[k] = {static_cast<float>(grey * white_[0] * std::exp(log_factor_[0] * x)),
                static_cast<float>(grey * white_[1] * std::exp(log_factor_[1] * x)),
                static_cast<float>(grey * white_[2] * std::exp(log_factor_[2] * x))};
    } else {
      out[k] = {static_cast<float>(grey * white_[0]), static_cast<float>(grey * white_[1]),
                static_cast<float>(grey * white_[2])};
    }
  }
}

}  // namespace habanero::optics
