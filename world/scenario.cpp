#include "world/scenario.h"

#include <cmath>
#include <numbers>
#include <utility>

#include "core/error.h"

namespace habanero::world {

ScenarioModel read_scenario(const core::ModelNode& root, const std::string& file) {
  using core::Range;
  ScenarioModel s;
  s.name = root.text("name");
  const std::string arena = root.child("arena").text("file");
  s.arena_file = std::filesystem::path(file).parent_path() / arena;
  auto run = root.child("run");
  s.robots = run.integer("robots", 1, 1000);
  s.duration = run.number("duration", Range::positive());
  auto start = root.child("start");
  const std::string shape = start.choice("shape", {"ellipse", "rectangle", "ring"});
  s.start.shape = shape == "ellipse"     ? StartRegion::Shape::kEllipse
                  : shape == "rectangle" ? StartRegion::Shape::kRectangle
                                         : StartRegion::Shape::kRing;
  s.start.x = start.number("x");
  s.start.y = start.number("y");
  s.start.half_x = start.number("half_x", Range::non_negative());
  s.start.half_y = start.number("half_y", Range::non_negative());
  if (s.start.shape == StartRegion::Shape::kRing) {
    s.start.jitter_x = start.number("jitter_x", Range::non_negative());
    s.start.jitter_y = start.number("jitter_y", Range::non_negative());
    s.start.lower_half = start.choice("arc", {"full", "lower"}) == "lower";
  }
  const std::string yaw = start.text("yaw", "random");
  if (yaw == "random") {
    s.start.random_yaw = true;
  } else {
    s.start.random_yaw = false;
    s.start.yaw = start.number("yaw");
  }
  s.start.min_separation = start.number("min_separation", 0.08, Range::non_negative());
  return s;
}

std::vector<Pose2> place_robots(const StartRegion& region, int n, core::RandomStream& random) {
  std::vector<Pose2> poses;
  poses.reserve(static_cast<std::size_t>(n));
  constexpr int kAttemptsPerRobot = 10000;
  for (int i = 0; i < n; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < kAttemptsPerRobot && !placed; ++attempt) {
      Pose2 p{0.0, 0.0, region.yaw};
      if (region.shape == StartRegion::Shape::kRing) {
        const double lo = region.lower_half ? 0.0 : -1.0;
        double a = random.uniform(lo, 1), b = random.uniform(lo, 1);
        const double c = random.uniform(-1, 1), d = random.uniform(-1, 1);
        if (b < a) std::swap(a, b);
        if (b == 0.0) continue;  // a / b undefined (probability zero)
        const double theta = -std::numbers::pi * a / b;
        p.x = region.x + region.jitter_x * c + region.half_x * std::cos(theta);
        p.y = region.y + region.jitter_y * d + region.half_y * std::sin(theta);
      } else {
        const double u = random.uniform(-1, 1), v = random.uniform(-1, 1);
        if (region.shape == StartRegion::Shape::kEllipse && u * u + v * v > 1) continue;
        p.x = region.x + u * region.half_x;
        p.y = region.y + v * region.half_y;
      }
      if (region.random_yaw) p.yaw = random.uniform(-std::numbers::pi, std::numbers::pi);
      placed = true;
      for (const auto& q : poses) {
        if (std::hypot(p.x - q.x, p.y - q.y) < region.min_separation) {
          placed = false;
          break;
        }
      }
      if (placed) poses.push_back(p);
    }
    if (!placed) {
      throw core::UsageError("cannot place " + std::to_string(n) +
                             " robots in the start region without overlap (placed " +
                             std::to_string(i) + ")");
    }
  }
  return poses;
}

}  // namespace habanero::world
