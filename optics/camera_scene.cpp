#include "optics/camera_scene.h"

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

void FunctionFloor::reflectance(std::span<const Eigen::Vector2d> points, std::span<Rgb> out) const {
  for (std::size_t k = 0; k < points.size(); ++k) out[k] = f_(points[k]);
}

}  // namespace habanero::optics
