// Start poses of the original stack: the abstract profile's <start stream="argos"> against the
// poses ARGoS3 and the Habanero loop functions printed for 20 seeds of each mission.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "sim/model_set.h"
#include "world/argos_start.h"

namespace habanero::testing {
namespace {

struct Recorded {
  std::string mission;
  unsigned seed;
  int robot;
  double x, y, yaw;
};

std::vector<Recorded> recorded_poses() {
  std::ifstream in(std::string(HABANERO_SOURCE_DIR) + "/tests/data/argos/start/poses.csv");
  std::vector<Recorded> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("mission,", 0) == 0) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream f(line);
    Recorded r;
    f >> r.mission >> r.seed >> r.robot >> r.x >> r.y >> r.yaw;
    rows.push_back(r);
  }
  return rows;
}

double angle_between(double a, double b) {
  return std::abs(std::remainder(a - b, 2 * std::numbers::pi));
}

TEST(ArgosStart, MatchesTheOriginalSeedForSeed) {
  const auto rows = recorded_poses();
  ASSERT_EQ(rows.size(), 4u * 20u * 8u);
  std::map<std::string, app::ModelSet> models;
  int checked = 0;
  for (const auto& r : rows) {
    if (!models.count(r.mission)) {
      app::ModelSources src;
      src.mission = r.mission;
      src.profile = "abstract";
      models.emplace(r.mission, app::load_model_set(src));
    }
    const auto& m = models.at(r.mission);
    ASSERT_TRUE(m.abstract.argos_start.has_value());
    const auto poses =
        world::argos_start_poses(m.scenario.start, 8, r.seed, m.arena, *m.abstract.argos_start);
    const auto& p = poses.at(static_cast<std::size_t>(r.robot));
    EXPECT_NEAR(p.x, r.x, 1e-9) << r.mission << " seed " << r.seed << " robot " << r.robot;
    EXPECT_NEAR(p.y, r.y, 1e-9) << r.mission << " seed " << r.seed << " robot " << r.robot;
    EXPECT_LT(angle_between(p.yaw, r.yaw), 1e-9)
        << r.mission << " seed " << r.seed << " robot " << r.robot;
    ++checked;
  }
  EXPECT_EQ(checked, 640);
}

TEST(ArgosStart, RefusesAnEllipseAndAnImpossibleStart) {
  app::ModelSources src;
  src.mission = "decision-making";
  src.profile = "abstract";
  const auto m = app::load_model_set(src);
  auto region = m.scenario.start;
  region.shape = world::StartRegion::Shape::kEllipse;
  EXPECT_THROW(world::argos_start_poses(region, 8, 1, m.arena, *m.abstract.argos_start),
               core::UsageError);
  // 8 robots (0.07 m across) do not fit in a 2 cm square: after the original's 1000 trials a
  // robot the draw is refused, as the original stops.
  region = m.scenario.start;
  region.half_x = region.half_y = 0.01;
  EXPECT_THROW(world::argos_start_poses(region, 8, 1, m.arena, *m.abstract.argos_start),
               core::UsageError);
}

}  // namespace
}  // namespace habanero::testing
