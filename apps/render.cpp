#include "apps/render.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace habanero::app {

namespace {
cv::Scalar bgr(double r, double g, double b) { return {b * 255, g * 255, r * 255}; }

cv::Scalar led_bgr(world::LedColour c) {
  switch (c) {
    case world::LedColour::kRed:
      return bgr(1, 0.1, 0.1);
    case world::LedColour::kGreen:
      return bgr(0.1, 0.85, 0.1);
    case world::LedColour::kBlue:
      return bgr(0.15, 0.3, 1);
    case world::LedColour::kCyan:
      return bgr(0.1, 0.9, 0.9);
    case world::LedColour::kMagenta:
      return bgr(0.9, 0.1, 0.9);
    case world::LedColour::kYellow:
      return bgr(0.95, 0.9, 0.1);
    case world::LedColour::kWhite:
      return bgr(1, 1, 1);
    case world::LedColour::kOff:
      break;
  }
  return bgr(0.45, 0.4, 0.35);
}
}  // namespace

constexpr int kLegendWidth = 230;  // px, the panel on the right

TopDownRenderer::TopDownRenderer(const world::ArenaModel& arena, double ppm, std::string caption)
    : scale_(ppm), caption_(std::move(caption)) {
  // Clip huge validation floors to 4 x 4 m around the origin.
  const double xmin = std::max(arena.floor_x_min, -2.0), xmax = std::min(arena.floor_x_max, 2.0);
  const double ymin = std::max(arena.floor_y_min, -2.0), ymax = std::min(arena.floor_y_max, 2.0);
  x0_ = xmin;
  y1_ = ymax;
  arena_width_ = static_cast<int>(std::ceil((xmax - xmin) * scale_)) & ~1;  // even: codecs like it
  width_ = arena_width_ + kLegendWidth;
  arena_height_ = static_cast<int>(std::ceil((ymax - ymin) * scale_)) & ~1;
  height_ = std::max(arena_height_, 360);  // room for the legend
  floor_step_ = 2;
}

cv::Point TopDownRenderer::to_pixel(double x, double y) const {
  return {static_cast<int>(std::lround((x - x0_) * scale_)),
          static_cast<int>(std::lround((y1_ - y) * scale_))};
}

void TopDownRenderer::draw(const automode::SwarmSimulation& sim, const std::vector<int>& states,
                           cv::Mat& out) {
  out.create(height_, width_, CV_8UC3);
  out.setTo(cv::Scalar(255, 255, 255));
  for (int r = 0; r < arena_height_; r += floor_step_) {
    for (int c = 0; c < arena_width_; c += floor_step_) {
      const double x = x0_ + (c + 0.5 * floor_step_) / scale_;
      const double y = y1_ - (r + 0.5 * floor_step_) / scale_;
      const Eigen::Vector3d rgb = sim.floor_rgb({x, y}).cwiseMin(1.0).cwiseMax(0.0);
      // The block's pixels written directly (cv::rectangle's conversion of the colour, a tenth
      // of its cost: a video draws 160,000 blocks a frame).
      const cv::Vec3b pixel(cv::saturate_cast<uchar>(rgb.z() * 255),
                            cv::saturate_cast<uchar>(rgb.y() * 255),
                            cv::saturate_cast<uchar>(rgb.x() * 255));
      for (int dr = 0; dr < floor_step_ && r + dr < arena_height_; ++dr) {
        auto* row = out.ptr<cv::Vec3b>(r + dr);
        for (int dc = 0; dc < floor_step_ && c + dc < arena_width_; ++dc) row[c + dc] = pixel;
      }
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
    const auto body = v.uv_leds == 9   ? bgr(0.55, 0.1, 0.55)
                      : v.uv_leds == 3 ? bgr(0.75, 0.45, 0.75)
                                       : bgr(0.25, 0.25, 0.3);
    cv::circle(out, centre, radius, body, cv::FILLED, cv::LINE_AA);
    cv::circle(out, centre, radius, bgr(0, 0, 0), 1, cv::LINE_AA);
    const auto nose = to_pixel(v.position.x() + v.radius * std::cos(v.yaw),
                               v.position.y() + v.radius * std::sin(v.yaw));
    cv::line(out, centre, nose, bgr(1, 1, 1), 2, cv::LINE_AA);
    if (i < static_cast<int>(states.size())) {
      cv::putText(out, std::to_string(states[static_cast<std::size_t>(i)]),
                  centre + cv::Point(radius, -radius), cv::FONT_HERSHEY_SIMPLEX, 0.45, bgr(0, 0, 0),
                  1, cv::LINE_AA);
    }
  }
  draw_legend(sim, !states.empty(), out);
}

// The legend panel: caption, time, the robot's symbols, the blocks' colours lit now, the
// floor's trail colour and a scale bar.
void TopDownRenderer::draw_legend(const automode::SwarmSimulation& sim, bool any_state,
                                  cv::Mat& out) const {
  const int x = arena_width_;
  cv::rectangle(out, {x, 0}, {width_ - 1, height_ - 1}, bgr(0.96, 0.96, 0.96), cv::FILLED);
  cv::line(out, {x, 0}, {x, height_ - 1}, bgr(0.6, 0.6, 0.6), 1);
  const auto text = [&](const std::string& s, cv::Point at, double size = 0.45) {
    cv::putText(out, s, at, cv::FONT_HERSHEY_SIMPLEX, size, bgr(0, 0, 0), 1, cv::LINE_AA);
  };
  int y = 24;
  if (!caption_.empty()) {
    text(caption_, {x + 10, y}, 0.5);
    y += 24;
  }
  char clock[32];
  std::snprintf(clock, sizeof clock, "t = %.1f s", sim.time());
  text(clock, {x + 10, y}, 0.6);
  y += 30;
  // Robots: body colour by UV module, nose = heading, number = FSM state.
  const int r = 9;
  const std::pair<cv::Scalar, const char*> bodies[] = {
      {bgr(0.25, 0.25, 0.3), "robot, UV off"},
      {bgr(0.75, 0.45, 0.75), "robot, UV thin (3 LEDs)"},
      {bgr(0.55, 0.1, 0.55), "robot, UV thick (9 LEDs)"}};
  for (const auto& [colour, label] : bodies) {
    const cv::Point c{x + 20, y - 4};
    cv::circle(out, c, r, colour, cv::FILLED, cv::LINE_AA);
    cv::circle(out, c, r, bgr(0, 0, 0), 1, cv::LINE_AA);
    cv::line(out, c, c + cv::Point(r, 0), bgr(1, 1, 1), 2, cv::LINE_AA);
    text(label, {x + 38, y});
    y += 24;
  }
  if (any_state) {
    text("N next to a robot:", {x + 10, y});
    y += 20;
    text("its FSM state (0-based)", {x + 10, y});
  } else {
    text("white line: heading", {x + 10, y});
  }
  y += 28;
  // The blocks lit now, by colour.
  std::vector<world::LedColour> lit;
  for (const auto& b : sim.arena().boxes) {
    if (!b.has_leds) continue;
    const auto c = b.colour_at(sim.time());
    if (c != world::LedColour::kOff && std::find(lit.begin(), lit.end(), c) == lit.end()) {
      lit.push_back(c);
    }
  }
  text(lit.empty() ? "blocks: none lit" : "blocks lit:", {x + 10, y});
  y += 22;
  for (const auto c : lit) {
    cv::rectangle(out, {x + 14, y - 12}, {x + 30, y + 2}, led_bgr(c), cv::FILLED);
    cv::rectangle(out, {x + 14, y - 12}, {x + 30, y + 2}, bgr(0.2, 0.2, 0.2), 1);
    text(world::to_string(c), {x + 38, y});
    y += 22;
  }
  y += 6;
  cv::rectangle(out, {x + 14, y - 12}, {x + 30, y + 2}, bgr(0.72, 0.16, 0.66), cv::FILLED);
  text("floor: pheromone trail", {x + 38, y});
  y += 34;
  // Scale bar: the largest of 1, 0.5, 0.2, 0.1 m that fits the panel.
  double bar = 1.0;
  for (double b : {1.0, 0.5, 0.2, 0.1}) {
    bar = b;
    if (b * scale_ <= kLegendWidth - 40) break;
  }
  const int length = static_cast<int>(std::lround(bar * scale_));
  cv::line(out, {x + 14, y}, {x + 14 + length, y}, bgr(0, 0, 0), 3);
  cv::line(out, {x + 14, y - 6}, {x + 14, y + 6}, bgr(0, 0, 0), 1);
  cv::line(out, {x + 14 + length, y - 6}, {x + 14 + length, y + 6}, bgr(0, 0, 0), 1);
  char scale[32];
  std::snprintf(scale, sizeof scale, "%g m", bar);
  text(scale, {x + 14, y + 22});
}

}  // namespace habanero::app
