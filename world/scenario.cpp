#include "world/scenario.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "core/error.h"
#include "core/format.h"

namespace habanero::world {

ScenarioModel read_scenario(const core::ModelNode& root, const std::string& file) {
  using core::Range;
  ScenarioModel s;
  s.name = root.text("name");
  const std::string arena = root.child("arena").text("file");
  s.arena_file = std::filesystem::path(file).parent_path() / arena;
  auto run = root.child("run");
  s.robots = run.integer("robots", 1, 1000);
  s.duration = run.number("duration", Range{0.0, 1e6, true, false}.usual(1, 3600));
  auto start = root.child("start");
  s.start.line = start.line();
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
  if (s.start.shape == StartRegion::Shape::kRectangle) {
    s.start.argos_draws =
        start.choice("argos_draws", {"x-then-y", "y-then-x"}, "x-then-y") == "y-then-x"
            ? StartRegion::ArgosDraws::kYThenX
            : StartRegion::ArgosDraws::kXThenY;
  }
  return s;
}

std::vector<Pose2> place_robots(const StartRegion& region, int n, core::RandomStream& random,
                                const std::function<bool(const Pose2&)>& allowed) {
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
      placed = !allowed || allowed(p);
      for (const auto& q : poses) {
        if (!placed) break;
        if (std::hypot(p.x - q.x, p.y - q.y) < region.min_separation) {
          placed = false;
          break;
        }
      }
      if (placed) poses.push_back(p);
    }
    if (!placed) {
      throw core::UsageError(
          "cannot place " + std::to_string(n) + " robots in the start region without overlap" +
          std::string(allowed ? " or walls" : "") + " (placed " + std::to_string(i) + ")");
    }
  }
  return poses;
}

namespace {
std::string point(double x, double y) {
  return "(" + core::format_number(x, 6) + ", " + core::format_number(y, 6) + ")";
}
std::string floor_extent(const ArenaModel& a) {
  return "x in [" + core::format_number(a.floor_x_min, 6) + ", " +
         core::format_number(a.floor_x_max, 6) + "], y in [" +
         core::format_number(a.floor_y_min, 6) + ", " + core::format_number(a.floor_y_max, 6) +
         "] m";
}
}  // namespace

bool disc_overlaps_box(const BoxSpec& b, double x, double y, double radius) {
  // The disc's centre in the box's frame, then the nearest point of its footprint.
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const double dx = x - b.x, dy = y - b.y;
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  const double nu = std::clamp(u, -b.size_x / 2, b.size_x / 2);
  const double nv = std::clamp(v, -b.size_y / 2, b.size_y / 2);
  return std::hypot(u - nu, v - nv) < radius;
}

std::string start_pose_problem(const ArenaModel& arena, double radius, double height,
                               const Pose2& pose) {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.yaw)) {
    return "not a finite pose";
  }
  const std::string at = point(pose.x, pose.y);
  if (pose.x - radius < arena.floor_x_min || pose.x + radius > arena.floor_x_max ||
      pose.y - radius < arena.floor_y_min || pose.y + radius > arena.floor_y_max) {
    return "a robot (radius " + core::format_number(radius, 6) + " m) at " + at +
           " m is not on the floor of arena '" + arena.name + "' (" + floor_extent(arena) + ")";
  }
  for (const auto& b : arena.boxes) {
    if (b.z - b.size_z / 2 >= height || b.z + b.size_z / 2 <= 0) continue;  // above or below
    if (disc_overlaps_box(b, pose.x, pose.y, radius)) {
      return "a robot (radius " + core::format_number(radius, 6) + " m) at " + at +
             " m overlaps box '" + b.name + "' of arena '" + arena.name + "' (centre " +
             point(b.x, b.y) + ")";
    }
  }
  for (const auto& cy : arena.cylinders) {
    if (std::hypot(pose.x - cy.x, pose.y - cy.y) < radius + cy.radius) {
      return "a robot (radius " + core::format_number(radius, 6) + " m) at " + at +
             " m overlaps the cylinder at " + point(cy.x, cy.y) + " of arena '" + arena.name + "'";
    }
  }
  return "";
}

std::string start_region_problem(const ArenaModel& arena, const StartRegion& r, double radius) {
  // A ring reaches its semi-axes plus its jitter (zero for the other shapes).
  const double hx = r.half_x + r.jitter_x, hy = r.half_y + r.jitter_y;
  if (r.x - hx - radius < arena.floor_x_min || r.x + hx + radius > arena.floor_x_max ||
      r.y - hy - radius < arena.floor_y_min || r.y + hy + radius > arena.floor_y_max) {
    return "the start region (centre " + point(r.x, r.y) + ", half sizes " +
           core::format_number(hx, 6) + " x " + core::format_number(hy, 6) +
           " m) with a robot's radius (" + core::format_number(radius, 6) +
           " m) reaches off the floor of arena '" + arena.name + "' (" + floor_extent(arena) + ")";
  }
  return "";
}

}  // namespace habanero::world
