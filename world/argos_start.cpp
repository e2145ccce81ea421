#include "world/argos_start.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>

#include "core/error.h"

namespace habanero::world {

namespace {

// One of ARGoS3's generators: MT19937 (std::mt19937 is the same generator, seeded by the same
// init_genrand), and its Uniform(lo, hi) for doubles, as CRange::MapValueIntoRange computes it.
class ArgosRng {
 public:
  explicit ArgosRng(std::uint32_t seed) : mt_(seed) {}
  std::uint32_t next() { return static_cast<std::uint32_t>(mt_()); }
  double uniform(double lo, double hi) {
    const double normalised = static_cast<double>(next()) / static_cast<double>(0xFFFFFFFFu);
    return normalised * (hi - lo) + lo;
  }
  // A seed for a new generator of the category: Uniform(CRange<UInt32>(1, 2^32 - 1)).
  std::uint32_t seed() {
    const double normalised = static_cast<double>(next()) / static_cast<double>(0xFFFFFFFFu);
    return static_cast<std::uint32_t>(normalised * static_cast<double>(0xFFFFFFFEu) + 1.0);
  }
  // Gaussian(): only its draws matter here (the orientations it gives are replaced).
  void gaussian() {
    double a = 0, b = 0;
    do {
      a = uniform(-1.0, 1.0);
      b = uniform(-1.0, 1.0);
    } while (a * a + b * b >= 1.0);
  }

 private:
  std::mt19937 mt_;
};

double six_digits(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return std::strtod(text, nullptr);
}

struct Disc {
  double x, y;
};

bool overlaps(const ArenaModel& arena, double radius, const std::vector<Disc>& robots,
              std::size_t self, double x, double y) {
  for (std::size_t j = 0; j < robots.size(); ++j) {
    if (j == self) continue;
    const double dx = x - robots[j].x, dy = y - robots[j].y;
    if (dx * dx + dy * dy < 4.0 * radius * radius) return true;
  }
  for (const auto& b : arena.boxes) {
    if (disc_overlaps_box(b, x, y, radius)) return true;
  }
  for (const auto& c : arena.cylinders) {
    if (std::hypot(x - c.x, y - c.y) < radius + c.radius) return true;
  }
  return false;
}

}  // namespace

std::vector<Pose2> argos_start_poses(const StartRegion& region, int n, std::uint32_t seed,
                                     const ArenaModel& arena, const ArgosStartSetup& setup) {
  if (region.shape == StartRegion::Shape::kEllipse) {
    throw core::UsageError(
        "ARGoS3 start poses: the original has no elliptical start region "
        "(use shape=\"ring\" or \"rectangle\")");
  }
  ArgosRng seeder(seed);
  auto next_generator = [&] { return seeder.seed(); };
  ArgosRng simulator(next_generator());
  for (int k = 0; k < setup.generators_before; ++k) next_generator();

  // <distribute>: uniform in [-half, half]^2, robot after robot.
  const double r = setup.robot_radius;
  const double h = setup.distribute_half;
  std::vector<Disc> robots;
  for (int i = 0; i < n; ++i) {
    for (int trial = 0;; ++trial) {
      if (trial > setup.distribute_max_trials) {
        throw core::UsageError("ARGoS3 start poses: <distribute> placed only " + std::to_string(i) +
                               " robots");
      }
      // The position goes through the entity's XML attribute, written with the stream's
      // default 6 significant digits.
      const double x = six_digits(simulator.uniform(-h, h));
      const double y = six_digits(simulator.uniform(-h, h));
      for (int axis = 0; axis < 3; ++axis) simulator.gaussian();
      for (int k = 0; k < setup.generators_per_trial; ++k) next_generator();
      if (!overlaps(arena, r, robots, robots.size(), x, y)) {
        robots.push_back({x, y});
        break;
      }
    }
  }
  for (int k = 0; k < setup.generators_after; ++k) next_generator();

  // The loop functions: each robot in the order of its id ("epuck" + number) as a string.
  ArgosRng loop(next_generator());
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(),
            [](int a, int b) { return std::to_string(a) < std::to_string(b); });
  std::vector<Pose2> poses(static_cast<std::size_t>(n));
  for (const int i : order) {
    bool placed = false;
    for (int trial = 0; trial < 1000 && !placed; ++trial) {
      double x = 0, y = 0;
      if (region.shape == StartRegion::Shape::kRing) {
        const double lo = region.lower_half ? 0.0 : -1.0;
        double a = loop.uniform(lo, 1.0), b = loop.uniform(lo, 1.0);
        const double c = loop.uniform(-1.0, 1.0), d = loop.uniform(-1.0, 1.0);
        if (b < a) std::swap(a, b);
        // The original's arithmetic: c r / 2 + r cos(2 (-pi / 2) (a / b)), and 1.4 r for y.
        const double angle = 2 * -(std::numbers::pi / 2) * (a / b);
        x = region.x + (region.jitter_x * c) + region.half_x * std::cos(angle);
        y = region.y + (region.jitter_y * d) + region.half_y * std::sin(angle);
      } else if (region.argos_draws == StartRegion::ArgosDraws::kXThenY) {
        // DECISION MAKING's loop functions write the bounds as float literals (0.455f, 0.705f).
        auto as_float = [](double v) { return static_cast<double>(static_cast<float>(v)); };
        x = loop.uniform(as_float(region.x - region.half_x), as_float(region.x + region.half_x));
        y = loop.uniform(as_float(region.y - region.half_y), as_float(region.y + region.half_y));
      } else {
        const double a = loop.uniform(0.0, 1.0);
        const double b = loop.uniform(-1.0, 1.0);
        y = (region.y - region.half_y) + a * (2 * region.half_y);
        x = region.x + b * region.half_x;
      }
      const double yaw = loop.uniform(0.0, 2 * std::numbers::pi);
      if (!overlaps(arena, r, robots, static_cast<std::size_t>(i), x, y)) {
        robots[static_cast<std::size_t>(i)] = {x, y};
        poses[static_cast<std::size_t>(i)] = {x, y, region.random_yaw ? yaw : region.yaw};
        placed = true;
      }
    }
    if (!placed) {
      throw core::UsageError("ARGoS3 start poses: cannot place robot " + std::to_string(i) +
                             " in 1000 trials (the original stops there too)");
    }
  }
  return poses;
}

}  // namespace habanero::world
