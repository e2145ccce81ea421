#include "optics/camera_mirror.h"

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace habanero::optics {

namespace {

constexpr int kSupersampling = 4;  // per axis and polar cell

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += (s.empty() ? "" : "; ") + l;
  return s;
}

}  // namespace

MirrorImageMapper::MirrorImageMapper(const CameraModel& model) : model_(model) {
  if (const auto problems = model.validate(); !problems.empty()) {
    throw std::invalid_argument("camera model: " + join(problems));
  }
  const auto& g = model_.mirror_image;
  const double handedness = g.mirrored ? -1.0 : 1.0;
  const double step_phi = 2.0 * std::numbers::pi / model_.bearings;
  const double step_rho = model_.radial_step();
  const double inner = model_.inner_radius();

  // Sub-sample (a, b) of cell (row j, column i) sits at the centre of its 1/4 × 1/4 sub-cell.
  map_x_.create(model_.bearings * kSupersampling, model_.radial_bins * kSupersampling, CV_32F);
  map_y_.create(map_x_.size(), CV_32F);
  for (int r = 0; r < map_x_.rows; ++r) {
    // Row j is centred on bearing j Δφ, so its cell spans ±Δφ/2.
    const double phi = ((r + 0.5) / kSupersampling - 0.5) * step_phi;
    const double angle = g.forward_angle + handedness * phi;
    const double ca = std::cos(angle);
    const double sa = std::sin(angle);
    auto* mx = map_x_.ptr<float>(r);
    auto* my = map_y_.ptr<float>(r);
    for (int c = 0; c < map_x_.cols; ++c) {
      const double rho = inner + (c + 0.5) / kSupersampling * step_rho;
      mx[c] = static_cast<float>(g.centre_x + rho * ca);
      my[c] = static_cast<float>(g.centre_y - rho * sa);  // image y points down
    }
  }

  cell_of_pixel_.create(g.height, g.width, CV_32S);
  for (int y = 0; y < g.height; ++y) {
    auto* cell = cell_of_pixel_.ptr<int>(y);
    for (int x = 0; x < g.width; ++x) {
      const double dx = x - g.centre_x;
      const double dy = g.centre_y - y;
      const double rho = std::hypot(dx, dy);
      const int col = static_cast<int>(std::floor((rho - inner) / step_rho));
      if (col < 0 || col >= model_.radial_bins) {
        cell[x] = -1;
        continue;
      }
      double phi = handedness * (std::atan2(dy, dx) - g.forward_angle);
      int row = static_cast<int>(std::lround(phi / step_phi)) % model_.bearings;
      if (row < 0) row += model_.bearings;
      cell[x] = row * model_.radial_bins + col;
    }
  }
}

void MirrorImageMapper::to_polar(const cv::Mat& mirror, cv::Mat& polar) {
  const auto& g = model_.mirror_image;
  if (mirror.type() != CV_8UC3 || mirror.cols != g.width || mirror.rows != g.height) {
    throw std::invalid_argument("MirrorImageMapper::to_polar: expected a " +
                                std::to_string(g.width) + " x " + std::to_string(g.height) +
                                " 8-bit 3-channel image");
  }
  cv::remap(mirror, fine_, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  // INTER_AREA with an integer factor is the plain mean of each 4 × 4 block.
  cv::resize(fine_, polar, cv::Size(model_.radial_bins, model_.bearings), 0.0, 0.0, cv::INTER_AREA);
}

void MirrorImageMapper::to_mirror(const cv::Mat& polar, cv::Mat& mirror) const {
  if (polar.type() != CV_8UC3 || polar.rows != model_.bearings ||
      polar.cols != model_.radial_bins) {
    throw std::invalid_argument(
        "MirrorImageMapper::to_mirror: expected a " + std::to_string(model_.bearings) + " x " +
        std::to_string(model_.radial_bins) + " (bearings x radial bins) 8-bit 3-channel image");
  }
  const auto& g = model_.mirror_image;
  mirror.create(g.height, g.width, CV_8UC3);
  const cv::Mat continuous = polar.isContinuous() ? polar : polar.clone();
  const auto* source = continuous.ptr<cv::Vec3b>(0);
  for (int y = 0; y < g.height; ++y) {
    const auto* cell = cell_of_pixel_.ptr<int>(y);
    auto* px = mirror.ptr<cv::Vec3b>(y);
    for (int x = 0; x < g.width; ++x) px[x] = cell[x] < 0 ? cv::Vec3b(0, 0, 0) : source[cell[x]];
  }
}

}  // namespace habanero::optics
