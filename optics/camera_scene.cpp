#include "optics/camera_scene.h"

#include <algorithm>
#include <cmath>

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

bool BlobBound::excludes(const Rgb& r) const {
  // The levels as the renderer computes them, then every byte the noise and the rounding can
  // make of each, with a margin far above float rounding (1e-3 of a level).
  constexpr double kMargin = 1e-3;
  const float level[3] = {r.r * scale[0], r.g * scale[1], r.b * scale[2]};
  double hi[3], lo[3];
  for (int c = 0; c < 3; ++c) {
    // NaN, or so large that the 8-bit conversion wraps (it saturates only within int range):
    // kept.
    if (!(std::abs(level[c]) <= 1e6f)) return false;
    // Bytes saturate at both ends.
    hi[c] = std::clamp(level[c] + (noise + 0.5 + kMargin), 0.0, 255.0);
    lo[c] = std::clamp(level[c] - (noise + 0.5 + kMargin), 0.0, 255.0);
  }
  const double v_hi = std::max({hi[0], hi[1], hi[2]});
  if (v_hi < value_floor) return true;
  // A kept pixel has v >= value_floor and v >= its largest lower bound; its spread is at most
  // v_hi − min(lo).
  const double v_lo = std::max({static_cast<double>(value_floor), lo[0], lo[1], lo[2]});
  const double spread_hi = v_hi - std::min({lo[0], lo[1], lo[2]});
  return spread_hi * 255.0 < saturation_floor * v_lo;
}

void FloorAppearance::reflectance_for_blobs(std::span<const Eigen::Vector2d> points,
                                            std::span<Rgb> out, const BlobBound&) const {
  reflectance(points, out);
}

void FunctionFloor::reflectance(std::span<const Eigen::Vector2d> points, std::span<Rgb> out) const {
  for (std::size_t k = 0; k < points.size(); ++k) out[k] = f_(points[k]);
}

}  // namespace habanero::optics
