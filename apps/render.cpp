#include "apps/render.h"

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace habanero::app {

namespace {
cv::Scalar bgr(double r, double g, double b) { return {b * 255, g * 255, r * 255}; }

cv::Scalar led_bgr(world::LedColour c) {
  switch (c) {
    case world::LedColour::kRed: return bgr(1, 0.1, 0.1);
    case world::LedColour::kGreen: return bgr(0.1, 0.85, 0.1);
    case world::LedColour::kBlue: return bgr(0.15, 0.3, 1);
    case world::LedColour::kCyan: return bgr(0.1, 0.9, 0.9);
    case world::LedColour::kMagenta: return bgr(0.9, 0.1, 0.9);
    case world::LedColour::kYellow: return bgr(0.95, 0.9, 0.1);
    case world::LedColour::kWhite: return bgr(1, 1, 1);
    case world::LedColour::kOff: break;
  }
  return bgr(0.45, 0.4, 0.35);
}
}  // namespace

TopDownRenderer::TopDownRenderer(const world::ArenaModel& arena, double ppm) : scale_(ppm) {
  // Clip huge validation floors to 4 x 4 m around the origin.
  const double xmin = std::max(arena.floor_x_min, -2.0), xmax = std::min(arena.floor_x_max, 2.0);
  const double ymin = std::max(arena.floor_y_min, -2.0), ymax = std::min(arena.floor_y_max, 2.0);
  x0_ = xmin;
  y1_ = ymax;
  width_ = static_cast<int>(std::ceil((xmax - xmin) * scale_)) & ~1;  // even: codecs like it
  height_ = static_cast<int>(std::ceil((ymax - ymin) * scale_)) & ~1;
  floor_step_ = 2;
}

cv::Point TopDownRenderer::to_pixel(double x, double y) const {
  return {static_cast<int>(std::lround((x - x0_) * scale_)),
          static_cast<int>(std::lround((y1_ - y) * scale_))};
}

void TopDownRenderer::draw(const automode::SwarmSimulation& sim, const std::vector<int>& states,
                           cv::Mat& out) {
  out.create(height_, width_, CV_8UC3);
  for (int r = 0; r < height_; r += floor_step_) {
    for (int c = 0; c < width_; c += floor_step_) {
      const double x = x0_ + (c + 0.5 * floor_step_) / scale_;
      const double y = y1_ - (r + 0.5 * floor_step_) / scale_;
      const Eigen::Vector3d rgb = sim.floor_rgb({x, y}).cwiseMin(1.0).cwiseMax(0.0);
      cv::rectangle(out, {c, r}, {c + floor_step_ - 1, r + floor_step_ - 1},
                    bgr(rgb.x(), rgb.y(), rgb.z()), cv::FILLED);
    }
  }
  const double t = sim.time();
  for (const auto& b : sim.arena().boxes) {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    std::vector<cv::Point> corners;
    for (auto [u, v] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const double lx = u * b.size_x / 2, ly = v * b.size_y / 2;
      corners.push_back(to_pixel(b.x + c * lx - s * ly, b.y + s * lx + c * ly));
    }
    const auto colour = b.has_leds ? led_bgr(b.colour_at(t)) : bgr(0.45, 0.4, 0.35);
    cv::fillConvexPoly(out, corners, colour, cv::LINE_AA);
    cv::polylines(out, corners, true, bgr(0.2, 0.2, 0.2), 1, cv::LINE_AA);
  }
  for (const auto& cyl : sim.arena().cylinders) {
    cv::circle(out, to_pixel(cyl.x, cyl.y), static_cast<int>(cyl.radius * scale_),
               bgr(0.45, 0.4, 0.35), cv::FILLED, cv::LINE_AA);
  }
  for (int i = 0; i < sim.robots(); ++i) {
    const auto v = sim.view(i);
    const auto centre = to_pixel(v.position.x(), v.position.y());
    const int radius = std::max(3, static_cast<int>(v.radius * scale_));
    const auto body = v.uv_leds == 9 ? bgr(0.55, 0.1, 0.55)
                      : v.uv_leds == 3 ? bgr(0.75, 0.45, 0.75)
                                       : bgr(0.25, 0.25, 0.3);
    cv::circle(out, centre, radius, body, cv::FILLED, cv::LINE_AA);
    cv::circle(out, centre, radius, bgr(0, 0, 0), 1, cv::LINE_AA);
    const auto nose = to_pixel(v.position.x() + v.radius * std::cos(v.yaw),
                               v.position.y() + v.radius * std::sin(v.yaw));
    cv::line(out, centre, nose, bgr(1, 1, 1), 2, cv::LINE_AA);
    if (i < static_cast<int>(states.size())) {
      cv::putText(out, std::to_string(states[static_cast<std::size_t>(i)]),
                  centre + cv::Point(radius, -radius), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  bgr(0, 0, 0), 1, cv::LINE_AA);
    }
  }
  char clock[32];
  std::snprintf(clock, sizeof clock, "t = %.1f s", t);
  cv::putText(out, clock, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, bgr(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace habanero::app
