// The abstract fidelity profile (the original ARGoS abstraction): kinematics against the exact
// unicycle, collisions, sensors against RM 4.1, the binary pheromone grid, the camera oracle,
// determinism and the profile file's errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "automode/controller.h"
#include "automode/fsm_string.h"
#include "core/error.h"
#include "missions/mission.h"
#include "sim/abstract_sim.h"

namespace habanero::automode {
namespace {

using ::testing::HasSubstr;
using V = Eigen::Vector2d;
using world::Pose2;
constexpr double kPi = std::numbers::pi;

std::string models_dir() { return HABANERO_MODELS_DIR; }

std::string shipped(const std::string& rel) {
  std::ifstream in(models_dir() + "/" + rel);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

const AbstractProfile& profile() {
  static const AbstractProfile p = load_abstract_profile(
      core::ModelDocument::load_file(models_dir() + "/profiles/abstract.xml"));
  return p;
}

const epuck::EpuckModel& epuck_model() {
  static const epuck::EpuckModel m =
      epuck::load_epuck_model(core::ModelDocument::load_file(models_dir() + "/epuck.xml"));
  return m;
}

// A 1.2 m square floor: the pheromone grid's cell centres are odd multiples of 0.015 m.
world::ArenaModel arena_from(const std::string& body) {
  return world::load_arena_model(core::ModelDocument::parse(
      "<arena name=\"test\"><floor x_min=\"-0.6\" x_max=\"0.6\" y_min=\"-0.6\" y_max=\"0.6\" "
      "colour=\"white\"/>" +
          body + "</arena>",
      "test-arena.xml"));
}

// The shipped profile with the simpler mechanisms it can switch to: LEDs hidden by any body
// across the 2D segment and floor cells never, rays along RM 4.1's angles from the body edge,
// equal shares of robot-robot corrections.
const AbstractProfile& plane_profile() {
  static const AbstractProfile p = [] {
    AbstractProfile q = profile();
    q.height_occlusion = false;
    q.proximity_ring_start.reset();
    q.proximity_ring_radius = q.body_radius;
    q.blocked_pushing = false;
    return q;
  }();
  return p;
}

AbstractSimulation make(const world::ArenaModel& arena, std::vector<Pose2> poses,
                        bool noise = false, std::uint64_t seed = 1,
                        const AbstractProfile& p = profile()) {
  const int n = static_cast<int>(poses.size());
  return AbstractSimulation(p, epuck_model(), arena, world::StartRegion{}, n, seed, noise,
                            std::move(poses));
}

void drive(AbstractSimulation& sim, int steps, double left, double right, int uv = 0) {
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < sim.robots(); ++i) sim.write(i, {left, right, uv});
    sim.step();
  }
}

std::vector<Rm41Blob> blobs_of(AbstractSimulation& sim, int i, BlobColour c) {
  Rm41Input in;
  sim.read(i, in);
  std::vector<Rm41Blob> out;
  for (const auto& b : in.seen_blobs()) {
    if (b.colour == c) out.push_back(b);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.angle < b.angle; });
  return out;
}

// ---------------------------------------------------------------------------------------------
// Kinematics

TEST(AbstractKinematics, StraightTenSecondsCoversOneMetre) {
  const auto arena = arena_from("");
  auto sim = make(arena, {{-0.5, 0.2, 0.3}});
  drive(sim, 100, 0.1, 0.1);
  const auto p = sim.pose(0);
  EXPECT_NEAR(std::hypot(p.x + 0.5, p.y - 0.2), 1.0, 1e-3);
  EXPECT_NEAR(std::atan2(p.y - 0.2, p.x + 0.5), 0.3, 1e-9);
  EXPECT_NEAR(p.yaw, 0.3, 1e-12);
  EXPECT_NEAR(sim.time(), 10.0, 1e-12);
}

TEST(AbstractKinematics, SpinInPlaceAtTwoVOverAxle) {
  const auto arena = arena_from("");
  for (double sign : {1.0, -1.0}) {
    auto sim = make(arena, {{0.1, -0.1, 0.0}});
    double turned = 0.0, last = 0.0;
    for (int k = 0; k < 10; ++k) {
      sim.write(0, {-0.05 * sign, 0.05 * sign, 0});
      sim.step();
      turned += std::remainder(sim.pose(0).yaw - last, 2 * kPi);
      last = sim.pose(0).yaw;
    }
    // 1 s at omega = 2 v / axle = 0.1 / 0.053 rad/s.
    EXPECT_NEAR(turned, sign * 0.1 / profile().wheel_separation, 1e-9);
    EXPECT_NEAR(sim.pose(0).x, 0.1, 1e-12);
    EXPECT_NEAR(sim.pose(0).y, -0.1, 1e-12);
  }
}

// <dynamics>: speed and turn rate ramp to the command at constant rates. From rest, a step at
// 0.12 m/s covers v dt - v^2 / 2a (the ramp's deficit); the next a full v dt; a turn from a
// standstill falls w^2 / 2 alpha short of w dt on its first step, then turns at w.
TEST(AbstractKinematics, BoundedAccelerationRampsSpeedAndTurnRate) {
  const auto arena = arena_from("");
  AbstractProfile p = profile();
  p.linear_acceleration = 2.7;
  p.angular_acceleration = 214.0;
  const double v = 0.12, dt = p.control_step;
  auto sim = make(arena, {{0.0, 0.0, 0.0}}, false, 1, p);
  drive(sim, 1, v, v);
  EXPECT_NEAR(sim.pose(0).x, v * dt - v * v / (2 * 2.7), 1e-12);
  drive(sim, 1, v, v);
  EXPECT_NEAR(sim.pose(0).x, 2 * v * dt - v * v / (2 * 2.7), 1e-12);
  // Stop, then spin: the forward speed ramps down (the robot coasts v^2 / 2a), the turn rate up.
  drive(sim, 1, 0.0, 0.0);
  EXPECT_NEAR(sim.pose(0).x, 2 * v * dt, 1e-12);
  const double w = 2 * v / p.wheel_separation;
  drive(sim, 1, -v, v);
  EXPECT_NEAR(sim.pose(0).yaw, w * dt - w * w / (2 * 214.0), 1e-12);
  drive(sim, 1, -v, v);
  EXPECT_NEAR(sim.pose(0).yaw, std::remainder(2 * w * dt - w * w / (2 * 214.0), 2 * kPi), 1e-12);
  // Without <dynamics> the first step is a full v dt.
  auto instant = make(arena, {{0.0, 0.0, 0.0}});
  drive(instant, 1, v, v);
  EXPECT_NEAR(instant.pose(0).x, v * dt, 1e-12);
}

// <dynamics> against a wall: a robot held back by a contact keeps only the speed it achieved
// along its heading, as the original's contacts stop the body. Pressed against a wall at 30
// degrees, it slides along it at v sin 30 (0.03 m/s along its heading); told to stop, it
// coasts from that speed (0.2 mm), within the 0.5 mm under which STOP counts a robot as
// stopped, not from the commanded 0.12 m/s (2.7 mm forward, 1.3 mm of it along the wall).
TEST(AbstractKinematics, BoundedAccelerationStartsFromTheSpeedAContactLeft) {
  const auto arena =
      arena_from("<box x=\"0.3\" y=\"0\" size_x=\"0.01\" size_y=\"1.0\" size_z=\"0.1\"/>");
  AbstractProfile p = profile();
  p.linear_acceleration = 2.7;
  p.angular_acceleration = 214.0;
  auto sim = make(arena, {{0.0, 0.0, kPi / 6}}, false, 1, p);
  drive(sim, 40, 0.12, 0.12);
  const V pressed = sim.view(0).position;
  EXPECT_NEAR(pressed.x(), 0.295 - profile().body_radius, 1e-9);  // at the wall
  drive(sim, 1, 0.0, 0.0);
  const double coast = (sim.view(0).position - pressed).norm();
  EXPECT_LT(coast, 0.0005);
  EXPECT_GT(coast, 0.0);  // it did still move: from 0.03 m/s, 0.03^2 / (2 x 2.7) = 0.17 mm
  EXPECT_EQ(sim.warnings(), 0);
}

TEST(AbstractKinematics, ArcRadiusMatchesWheelSpeeds) {
  const auto arena = arena_from("");
  auto sim = make(arena, {{0.0, 0.0, 0.0}});
  const double vl = 0.05, vr = 0.1, L = profile().wheel_separation;
  const double radius = 0.5 * L * (vr + vl) / (vr - vl);  // 0.0795 m, centre at (0, radius)
  const double omega = (vr - vl) / L;
  for (int k = 1; k <= 30; ++k) {
    sim.write(0, {vl, vr, 0});
    sim.step();
    const auto p = sim.pose(0);
    EXPECT_NEAR(std::hypot(p.x, p.y - radius), radius, 1e-12) << "step " << k;
    EXPECT_NEAR(std::remainder(p.yaw - omega * 0.1 * k, 2 * kPi), 0.0, 1e-12) << "step " << k;
  }
}

TEST(AbstractKinematics, CommandsAreClampedToRm41Limit) {
  const auto arena = arena_from("");
  auto sim = make(arena, {{0, 0, 0}});
  drive(sim, 10, 0.5, 0.5);
  EXPECT_NEAR(sim.pose(0).x, 0.12, 1e-12);
}

TEST(AbstractKinematics, WheelNoiseIsMultiplicative) {
  // v += v N(0, 0.05): a robot at rest stays exactly at rest; a moving one scatters.
  const auto arena = arena_from("");
  auto sim = make(arena, {{-0.5, 0, 0}, {0.5, 0, 0}}, /*noise=*/true, 7);
  for (int k = 0; k < 50; ++k) {
    sim.write(0, {0, 0, 0});
    sim.write(1, {0.1, 0.1, 0});
    sim.step();
  }
  EXPECT_EQ(sim.pose(0).x, -0.5);
  EXPECT_EQ(sim.pose(0).y, 0.0);
  EXPECT_EQ(sim.pose(0).yaw, 0.0);
  EXPECT_NE(sim.pose(1).yaw, 0.0);
  EXPECT_NEAR(sim.pose(1).x, 1.0, 0.05);  // 0.5 m within a few sigma of the mean
}

// ---------------------------------------------------------------------------------------------
// Collisions

TEST(AbstractCollisions, HeadOnRobotsTouchButDoNotOverlap) {
  const auto arena = arena_from("");
  auto sim = make(arena, {{-0.1, 0.0, 0.0}, {0.1, 0.0, kPi}});
  const double touch = 2 * profile().body_radius;
  for (int k = 0; k < 40; ++k) {
    drive(sim, 1, 0.12, 0.12);
    const double d = std::hypot(sim.pose(1).x - sim.pose(0).x, sim.pose(1).y - sim.pose(0).y);
    EXPECT_GE(d, touch - 1e-9) << "step " << k;
  }
  // Pushing equally: pressed together, symmetric about the start's midpoint.
  EXPECT_NEAR(sim.pose(1).x - sim.pose(0).x, touch, 1e-9);
  EXPECT_NEAR(sim.pose(0).x + sim.pose(1).x, 0.0, 1e-9);
  EXPECT_EQ(sim.warnings(), 0);
}

TEST(AbstractCollisions, PileOfEightStaysWithinTolerance) {
  // Eight robots driving at one point: every pair must end up touching at most, within the
  // profile's tolerance, every step.
  const auto arena = arena_from("");
  std::vector<Pose2> poses;
  for (int i = 0; i < 8; ++i) {
    const double a = 2 * kPi * i / 8;
    poses.push_back({0.25 * std::cos(a), 0.25 * std::sin(a), a + kPi});
  }
  auto sim = make(arena, poses);
  const double touch = 2 * profile().body_radius;
  double worst = 0.0;
  for (int k = 0; k < 60; ++k) {
    drive(sim, 1, 0.12, 0.12);
    for (int i = 0; i < 8; ++i) {
      for (int j = i + 1; j < 8; ++j) {
        const auto a = sim.view(i).position, b = sim.view(j).position;
        worst = std::max(worst, touch - (a - b).norm());
      }
    }
  }
  EXPECT_LE(worst, profile().overlap_tolerance);
  EXPECT_EQ(sim.warnings(), 0);
}

TEST(AbstractCollisions, EightRobotsJammedIntoACornerStayApartAndInside) {
  // Every robot steers for the octagon's north-east corner at full speed for 60 s: a pile
  // against two walls, the hardest case the missions make (AGGREGATION, GO-TO-COLOUR).
  const auto arena =
      world::load_arena_model(core::ModelDocument::load_file(models_dir() + "/arenas/octagon.xml"));
  world::StartRegion start;
  start.shape = world::StartRegion::Shape::kRectangle;
  start.half_x = 0.45;
  start.half_y = 0.7;
  AbstractSimulation sim(profile(), epuck_model(), arena, start, 8, 3, /*noise=*/true);
  const double touch = 2 * profile().body_radius;
  double worst = 0.0;
  for (int k = 0; k < 600; ++k) {
    for (int i = 0; i < 8; ++i) {
      const auto v = sim.view(i);
      const double a =
          std::remainder(std::atan2(0.7 - v.position.y(), 0.45 - v.position.x()) - v.yaw, 2 * kPi);
      if (a > 0.2) {
        sim.write(i, {-0.06, 0.06, 0});
      } else if (a < -0.2) {
        sim.write(i, {0.06, -0.06, 0});
      } else {
        sim.write(i, {0.12, 0.12, 0});
      }
    }
    sim.step();
    for (int i = 0; i < 8; ++i) {
      const auto p = sim.view(i).position;
      EXPECT_LE(std::abs(p.x()), 0.56 - profile().body_radius + 1e-3) << "step " << k;
      EXPECT_LE(std::abs(p.y()), 0.805 - profile().body_radius + 1e-3) << "step " << k;
      for (int j = i + 1; j < 8; ++j)
        worst = std::max(worst, touch - (p - sim.view(j).position).norm());
    }
  }
  EXPECT_LE(worst, profile().overlap_tolerance);
  EXPECT_GT(worst, 0.0);  // they did pile up
  EXPECT_EQ(sim.warnings(), 0);
  // They are in the corner: all within 0.3 m of (0.45, 0.7).
  for (int i = 0; i < 8; ++i) EXPECT_LT((sim.view(i).position - V(0.45, 0.7)).norm(), 0.3) << i;
}

TEST(AbstractCollisions, WallBlockStopsRobot) {
  // Wall face at x = 0.295: the robot's centre stops one radius short of it.
  const auto arena =
      arena_from("<box x=\"0.3\" y=\"0\" size_x=\"0.01\" size_y=\"0.25\" size_z=\"0.1\"/>");
  auto sim = make(arena, {{0.0, 0.01, 0.0}});
  drive(sim, 50, 0.12, 0.12);
  EXPECT_NEAR(sim.pose(0).x, 0.295 - profile().body_radius, 1e-9);
  EXPECT_NEAR(sim.pose(0).y, 0.01, 1e-9);
  EXPECT_EQ(sim.warnings(), 0);
}

// <collisions wall_friction>: a robot driving into a long wall at 30 degrees from its normal
// slides along it without friction (by sin 30 of its speed once in contact) and, with friction
// 1 (more than tan 30), keeps its place along the wall.
TEST(AbstractCollisions, WallFrictionHoldsARobotPressingIntoAWall) {
  const auto arena =
      arena_from("<box x=\"0.3\" y=\"0\" size_x=\"0.01\" size_y=\"1.0\" size_z=\"0.1\"/>");
  const double yaw = kPi / 6;  // 30 degrees from the wall's normal (+x)
  AbstractProfile sticky = profile();
  sticky.wall_friction = 1.0;
  auto free = make(arena, {{0.0, 0.0, yaw}});
  auto held = make(arena, {{0.0, 0.0, yaw}}, false, 1, sticky);
  drive(free, 40, 0.12, 0.12);
  drive(held, 40, 0.12, 0.12);
  // Both reach the wall after 0.26 m along x (25 steps of 1.04 cm), at y = 0.15; then 15 steps
  // of 0.6 cm along it without friction (y = 0.24), none with it.
  EXPECT_NEAR(free.pose(0).x, 0.295 - profile().body_radius, 1e-9);
  EXPECT_NEAR(held.pose(0).x, 0.295 - profile().body_radius, 1e-9);
  EXPECT_NEAR(free.pose(0).y, 0.24, 0.007);
  EXPECT_NEAR(held.pose(0).y, 0.15, 0.007);
  EXPECT_EQ(held.warnings(), 0);
}

TEST(AbstractCollisions, TurnedWallAndCylinderStopRobots) {
  // A block turned 45 degrees across robot 0's path (it slides along the face and round the
  // end) and a cylinder straight ahead of robot 1 (held one radius off, head-on).
  const double yaw = 0.785398, r = profile().body_radius;
  const auto arena = arena_from(
      "<box x=\"0.3\" y=\"0.3\" yaw=\"0.785398\" size_x=\"0.01\" size_y=\"0.25\" "
      "size_z=\"0.1\"/><cylinder x=\"0.3\" y=\"-0.3\" radius=\"0.05\" height=\"0.1\"/>");
  auto sim = make(arena, {{0.0, 0.3, 0.0}, {0.0, -0.3, 0.0}});
  const V ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
  double closest = 1.0;
  for (int k = 0; k < 60; ++k) {
    drive(sim, 1, 0.12, 0.12);
    const V d = sim.view(0).position - V(0.3, 0.3);
    const double gx = std::max(std::abs(d.dot(ax)) - 0.005, 0.0);
    const double gy = std::max(std::abs(d.dot(ay)) - 0.125, 0.0);
    const double gap = std::hypot(gx, gy);  // centre to the block's outline, m
    EXPECT_GE(gap, r - 1e-9) << "step " << k;
    closest = std::min(closest, gap);
  }
  EXPECT_NEAR(closest, r, 1e-9);             // it did press against the block
  EXPECT_GT(sim.view(0).position.x(), 0.4);  // and slid past it
  EXPECT_NEAR((sim.view(1).position - V(0.3, -0.3)).norm(), 0.05 + r, 1e-9);
  EXPECT_NEAR(sim.view(1).position.y(), -0.3, 1e-12);
  EXPECT_EQ(sim.warnings(), 0);
}

// ---------------------------------------------------------------------------------------------
// Sensors

TEST(AbstractProximity, WallAtTwoCentimetresReadsTheRm41Curve) {
  const auto& m = epuck_model();
  const auto arena =
      arena_from("<box x=\"0.3\" y=\"0\" size_x=\"0.01\" size_y=\"0.25\" size_z=\"0.1\"/>");
  // Sensor 0 pointed straight at the wall face (x = 0.295), its origin on the body edge 2 cm
  // from it.
  auto sim = make(arena, {{0.295 - 0.02 - profile().body_radius, 0.0, -m.proximity_angles[0]}},
                  false, 1, plane_profile());
  Rm41Input in;
  sim.read(0, in);
  const double d = 0.02;
  EXPECT_NEAR(in.proximity[0], 298.701 * d * d - 36.8961 * d + 1.08212, 1e-12);
  EXPECT_NEAR(in.proximity[0], m.proximity_response(d), 1e-12);
  for (int k : {3, 4}) EXPECT_EQ(in.proximity[static_cast<std::size_t>(k)], 0.0) << k;
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(in.proximity_angle[static_cast<std::size_t>(k)],
              m.proximity_angles[static_cast<std::size_t>(k)]);
  }
}

TEST(AbstractProximity, SeesOtherRobotsAndNothingInOpenSpace) {
  const auto& m = epuck_model();
  const double r = profile().body_radius;
  const auto arena = arena_from("");
  // Robot 1 to the left of robot 0 (sensor 2, heading pi/2), 3 cm between the bodies.
  auto sim =
      make(arena, {{0, 0, 0}, {0, 2 * r + 0.03, 0}, {0.4, 0.4, 0}}, false, 1, plane_profile());
  Rm41Input in;
  sim.read(0, in);
  EXPECT_NEAR(in.proximity[2], m.proximity_response(0.03), 1e-9);
  sim.read(1, in);  // robot 0 is on robot 1's right: sensor 5 heads 4.712318 ~ 3 pi / 2
  EXPECT_NEAR(in.proximity[5], m.proximity_response(0.03), 1e-4);
  sim.read(2, in);
  for (double v : in.proximity) EXPECT_EQ(v, 0.0);
}

TEST(AbstractGround, BlackGreyWhitePatchesThroughTheMajorityFilter) {
  const auto arena = arena_from(
      "<patch shape=\"disc\" colour=\"black\" x=\"-0.5\" y=\"0\" radius=\"0.1\"/>"
      "<patch shape=\"disc\" colour=\"grey\" x=\"0\" y=\"0\" radius=\"0.1\"/>");
  // Ground sensors are 3 cm ahead of the centre: put them on the patches' centres.
  for (bool noise : {false, true}) {
    auto sim = make(arena, {{-0.53, 0, 0}, {-0.03, 0, 0}, {0.47, 0, 0}}, noise, 3);
    Rm41Input in;
    // RM 4.1 pads its 15-value window with white: 3 black + 12 white reads white, 6 + 9 grey,
    // 12 black + 3 white black.
    const double black_expected[] = {1.0, 0.5, 0.5, 0.0, 0.0, 0.0};
    const double grey_expected[] = {1.0, 0.5, 0.5, 0.5, 0.5, 0.5};
    for (int k = 0; k < 6; ++k) {
      sim.read(0, in);
      EXPECT_EQ(in.ground, black_expected[k]) << "black, reading " << k << " noise " << noise;
      sim.read(1, in);
      EXPECT_EQ(in.ground, grey_expected[k]) << "grey, reading " << k << " noise " << noise;
      sim.read(2, in);
      EXPECT_EQ(in.ground, 1.0) << "white, reading " << k << " noise " << noise;
      drive(sim, 1, 0, 0);
    }
  }
}

TEST(AbstractGround, TenBlackValuesOfFifteenAreNotAMajority) {
  // Two sensors (y = -0.009, 0) over black, one (y = 0.009) over white: the full window holds
  // 10 black and 5 white values, and RM 4.1 wants MORE than 10 for black.
  const auto arena = arena_from(
      "<patch shape=\"polygon\" colour=\"black\"><vertex x=\"-0.5\" y=\"-0.5\"/>"
      "<vertex x=\"0.5\" y=\"-0.5\"/><vertex x=\"0.5\" y=\"0.0045\"/>"
      "<vertex x=\"-0.5\" y=\"0.0045\"/></patch>");
  auto sim = make(arena, {{0, 0, 0}});
  drive(sim, 10, 0, 0);
  Rm41Input in;
  sim.read(0, in);
  EXPECT_EQ(in.ground, 0.5);
}

TEST(AbstractGround, PheromoneIsInvisibleToGroundSensors) {
  const auto arena = arena_from("");
  // Standing on its own thick stamp: cells centred at (0.045, -0.015) and (0.045, 0.015) lie
  // under the ground sensors (0.035, 0.003 + {-0.009, 0, 0.009}).
  auto sim = make(arena, {{0.005, 0.003, 0}});
  drive(sim, 20, 0, 0, 9);
  for (double y : {-0.006, 0.003, 0.012}) ASSERT_TRUE(sim.magenta_at({0.035, y})) << y;
  Rm41Input in;
  sim.read(0, in);
  EXPECT_EQ(in.ground, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Pheromone

TEST(AbstractPheromone, ThickTrailBehindRobotGoneAfterExactly400Steps) {
  const auto arena = arena_from("");
  // From x = -0.3 to 0 at 0.1 m/s laying a thick trail; y = 0.003 keeps the grid's cell
  // centres (odd multiples of 0.015 m) off the stamp's boundary.
  auto sim = make(arena, {{-0.3, 0.003, 0.0}});
  drive(sim, 30, 0.1, 0.1, 9);
  ASSERT_NEAR(sim.pose(0).x, 0.0, 1e-12);

  const auto trail = blobs_of(sim, 0, BlobColour::kMagenta);
  ASSERT_FALSE(trail.empty());
  int behind_far = 0;
  for (const auto& b : trail) {
    EXPECT_LE(b.distance, profile().camera_range);
    EXPECT_GT(b.angle, -kPi);
    EXPECT_LE(b.angle, kPi);
    // Ahead of the robot only the last stamp around its centre is magenta.
    if (std::abs(b.angle) < kPi / 2) {
      EXPECT_LE(b.distance, profile().thick_stamp_radius + 1e-9);
    }
    if (std::abs(b.angle) > 2.8 && b.distance > 0.2) ++behind_far;
  }
  EXPECT_GT(behind_far, 0);
  EXPECT_EQ(sim.floor_rgb({-0.16, 0.003}), Eigen::Vector3d(0.8, 0.2, 0.8));
  EXPECT_EQ(sim.floor_rgb({-0.16, 0.2}), Eigen::Vector3d(1, 1, 1));
  EXPECT_GT(sim.floor_coloured_area(), 0.0);

  // Last stamp at step 30: magenta through step 429, white from step 430.
  for (int k = 0; k < 399; ++k) {
    sim.write(0, {0, 0, 0});
    sim.step();
  }
  EXPECT_EQ(sim.steps(), 429);
  EXPECT_GT(sim.floor_coloured_area(), 0.0);
  EXPECT_FALSE(blobs_of(sim, 0, BlobColour::kMagenta).empty());
  EXPECT_TRUE(sim.magenta_at({0.005, 0.003}));
  // Cell centre (-0.165, 0.015): last within 0.045 m of the robot at step 17, white from 417.
  EXPECT_FALSE(sim.magenta_at({-0.16, 0.003}));
  sim.write(0, {0, 0, 0});
  sim.step();
  EXPECT_EQ(sim.floor_coloured_area(), 0.0);
  EXPECT_TRUE(blobs_of(sim, 0, BlobColour::kMagenta).empty());
  EXPECT_FALSE(sim.magenta_at({0.005, 0.003}));
}

TEST(AbstractPheromone, ThinTrailIsNarrowerThanThick) {
  const auto arena = arena_from("");
  auto width_at = [](const AbstractSimulation& sim, double x) {
    int n = 0;
    for (int k = -200; k <= 200; ++k) n += sim.magenta_at({x, 0.0005 * k}) ? 1 : 0;
    return n * 0.0005;
  };
  auto thin = make(arena, {{-0.3, 0.003, 0.0}});
  auto thick = make(arena, {{-0.3, 0.003, 0.0}});
  drive(thin, 30, 0.1, 0.1, 3);
  drive(thick, 30, 0.1, 0.1, 9);
  // Cell centres within 0.02 m of y = 0.003: y = +-0.015 (2 rows, 0.06 m of floor); within
  // 0.045 m: y = -0.015, 0.015, 0.045 (3 rows, 0.09 m).
  EXPECT_NEAR(width_at(thin, -0.16), 0.06, 0.001);
  EXPECT_NEAR(width_at(thick, -0.16), 0.09, 0.001);
  EXPECT_LT(thin.floor_coloured_area(), thick.floor_coloured_area());
}

// The original's loop functions clear the robots' UV state on the first control step: nothing
// is stamped then (profile <pheromone stamp_from_step="2">); from the second step on, as before.
TEST(AbstractPheromone, NothingIsStampedOnTheFirstStep) {
  const auto arena = arena_from("");
  auto sim = make(arena, {{0.0, 0.003, 0.0}});
  ASSERT_EQ(profile().pheromone_stamp_from_step, 2);
  drive(sim, 1, 0.0, 0.0, 9);
  EXPECT_EQ(sim.floor_coloured_area(), 0.0);
  drive(sim, 1, 0.0, 0.0, 9);
  EXPECT_GT(sim.floor_coloured_area(), 0.0);
  EXPECT_TRUE(sim.magenta_at({0.0, 0.003}));
  AbstractProfile every_step = profile();
  every_step.pheromone_stamp_from_step = 1;
  auto first = make(arena, {{0.0, 0.003, 0.0}}, false, 1, every_step);
  drive(first, 1, 0.0, 0.0, 9);
  EXPECT_EQ(first.floor_coloured_area(), sim.floor_coloured_area());
}

// The octagon's grid is the original's 38 x 54 virtual floor LEDs (centres x = -0.555 + 0.03 i,
// y = -0.795 + 0.03 j), not a grid from the floor's corner (its rows would be 1 cm off).
TEST(AbstractPheromone, TheOctagonsGridIsTheOriginalsFloorLeds) {
  const auto octagon =
      world::load_arena_model(core::ModelDocument::load_file(models_dir() + "/arenas/octagon.xml"));
  ASSERT_TRUE(octagon.pheromone_grid.has_value());
  EXPECT_EQ(octagon.pheromone_grid->columns, 38);
  EXPECT_EQ(octagon.pheromone_grid->rows, 54);
  const double cell = profile().pheromone_pitch * profile().pheromone_pitch;
  // At the origin the thick stamp (0.045 m) covers the 4 cells centred at (+-0.015, +-0.015):
  // the next ones are 0.047 m away.
  auto centre = make(octagon, {{0.0, 0.0, 0.0}});
  drive(centre, 2, 0.0, 0.0, 9);
  EXPECT_NEAR(centre.floor_coloured_area(), 4 * cell, 1e-12);
  EXPECT_TRUE(centre.magenta_at({0.015, 0.015}));
  EXPECT_TRUE(centre.magenta_at({-0.015, -0.015}));
  // Against the north wall (its face at y = 0.805): the last row is y = 0.795, nothing beyond.
  auto north = make(octagon, {{0.003, 0.765, kPi / 2}});  // x = 0.003: off the cells' boundary
  drive(north, 2, 0.0, 0.0, 9);
  EXPECT_TRUE(north.magenta_at({0.015, 0.795}));
  EXPECT_FALSE(north.magenta_at({0.015, 0.815}));  // past the last cell's edge (0.81)
  EXPECT_NEAR(north.pose(0).y, 0.765, 1e-12);
  // Cells within 0.045 m of (0.003, 0.765): rows 0.735 and 0.795 at x = +-0.015, row 0.765 at
  // x = -0.015, 0.015, 0.045: 7 cells.
  EXPECT_NEAR(north.floor_coloured_area(), 7 * cell, 1e-12);
}

TEST(AbstractPheromone, AnArenasGridIsCheckedWithFileAndLine) {
  for (const auto& [grid, message] : std::vector<std::pair<std::string, std::string>>{
           {"<pheromone_grid x=\"0\" y=\"0\" columns=\"0\" rows=\"5\"/>", "'columns' = '0'"},
           {"<pheromone_grid x=\"0\" y=\"0\" columns=\"5\"/>", "rows"},
           {"<pheromone_grid x=\"zero\" y=\"0\" columns=\"5\" rows=\"5\"/>", "'x' = 'zero'"}}) {
    try {
      (void)arena_from(grid);
      ADD_FAILURE() << grid << " was accepted";
    } catch (const core::ModelError& e) {
      EXPECT_THAT(e.what(), HasSubstr("test-arena.xml:1")) << grid;
      EXPECT_THAT(e.what(), HasSubstr(message)) << grid;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Camera

const char* kBlueBlock =
    "<box name=\"blue\" x=\"0.2\" y=\"0.1\" size_x=\"0.01\" size_y=\"0.25\" size_z=\"0.1\">"
    "<leds colour=\"blue\" height=\"0.067\"/></box>"
    "<box name=\"late\" x=\"-0.2\" y=\"0\" size_x=\"0.01\" size_y=\"0.25\" size_z=\"0.1\">"
    "<leds colour=\"off\" height=\"0.067\"><switch t=\"0.5\" colour=\"green\"/></leds></box>"
    "<box name=\"far\" x=\"0.5\" y=\"-0.1\" size_x=\"0.01\" size_y=\"0.25\" size_z=\"0.1\">"
    "<leds colour=\"red\" height=\"0.067\"/></box>";

TEST(AbstractCamera, LitBlockSeenAtItsBearingAndDistance) {
  const auto arena = arena_from(kBlueBlock);
  const double yaw = 0.4;
  auto sim = make(arena, {{0, 0, yaw}});
  // LEDs on the face toward the floor's centre (x = 0.195), a quarter of 0.25 m either side
  // of the block's middle.
  const V leds[] = {{0.195, 0.1 - 0.0625}, {0.195, 0.1 + 0.0625}};
  const auto blue = blobs_of(sim, 0, BlobColour::kBlue);
  ASSERT_EQ(blue.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(blue[k].angle, std::atan2(leds[k].y(), leds[k].x()) - yaw, 1e-12);
    EXPECT_NEAR(blue[k].distance, leds[k].norm(), 1e-12);
  }
  EXPECT_TRUE(blobs_of(sim, 0, BlobColour::kRed).empty());  // 0.495 m away: out of range
  // The green block lights at t = 0.5 s; it is behind the robot, bearing near pi.
  drive(sim, 4, 0, 0);
  EXPECT_TRUE(blobs_of(sim, 0, BlobColour::kGreen).empty());
  drive(sim, 1, 0, 0);
  const auto green = blobs_of(sim, 0, BlobColour::kGreen);
  ASSERT_EQ(green.size(), 2u);
  for (const auto& g : green) {
    EXPECT_GT(std::abs(g.angle), kPi - 0.75);
    EXPECT_NEAR(g.distance, std::hypot(0.195, 0.0625), 1e-12);
  }
}

TEST(AbstractCamera, LedHiddenByRobotInBetween) {
  const auto arena = arena_from(kBlueBlock);
  // Robot 1 halfway to the lower LED (0.195, 0.0375); the line to the upper LED passes 4.8 cm
  // from its centre, outside its body.
  auto sim = make(arena, {{0, 0, 0}, {0.0975, 0.01875, 0}}, false, 1, plane_profile());
  const auto blue = blobs_of(sim, 0, BlobColour::kBlue);
  ASSERT_EQ(blue.size(), 1u);
  EXPECT_NEAR(blue[0].angle, std::atan2(0.1625, 0.195), 1e-12);
  // Robot 1 itself sees both.
  EXPECT_EQ(blobs_of(sim, 1, BlobColour::kBlue).size(), 2u);
  // With ARGoS's height test (the shipped profile) the line from the camera, 0.122 m high,
  // enters robot 1's outline a third of the way to the LED (0.067 m high), at 0.104 m: above
  // the 0.076 m body, so both LEDs are seen.
  auto tall = make(arena, {{0, 0, 0}, {0.0975, 0.01875, 0}});
  EXPECT_EQ(blobs_of(tall, 0, BlobColour::kBlue).size(), 2u);
  // A wall block (0.1 m high) across the line hides the LED at any entry point up to 0.1 m.
  const auto walled = arena_from(std::string(kBlueBlock) +
                                 "<box x=\"0.1\" y=\"0.02\" size_x=\"0.01\" size_y=\"0.03\" "
                                 "size_z=\"0.1\"/>");
  auto behind = make(walled, {{0, 0, 0}});
  const auto seen = blobs_of(behind, 0, BlobColour::kBlue);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_NEAR(seen[0].angle, std::atan2(0.1625, 0.195), 1e-12);
}

// Floor cells under and just behind a robot are hidden from the others (height test), and
// never with the plane test.
TEST(AbstractCamera, FloorCellsBehindARobotAreHiddenByItsBody) {
  const auto arena = arena_from("");
  // Robot 2 lays a thick stamp around (0.21, 0); robot 1 stands between it and robot 0.
  const std::vector<Pose2> poses{{0, 0, 0}, {0.1, 0, 0}, {0.21, 0, 0}};
  auto count = [&](const AbstractProfile& p) {
    auto sim = make(arena, poses, false, 1, p);
    for (int k = 0; k < 2; ++k) {  // the original stamps from the second step on
      for (int i = 0; i < 3; ++i) sim.write(i, {0, 0, i == 2 ? 9 : 0});
      sim.step();
    }
    return blobs_of(sim, 0, BlobColour::kMagenta);
  };
  const auto plane = count(plane_profile());
  const auto heights = count(profile());
  // The 4 cells within 0.045 m of (0.21, 0) all lie under robot 2: robot 0's lines to them
  // enter robot 2 low, so the height test hides them.
  ASSERT_EQ(plane.size(), 4u);
  EXPECT_LT(heights.size(), plane.size());
  // What stays visible is what the camera sees over both bodies: check each seen cell against
  // the rule directly (entry height above 0.076 m for every robot the line enters).
  const double zc = profile().camera_height, h = profile().body_height, r = profile().body_radius;
  for (const auto& b : plane) {
    const Eigen::Vector2d cell(b.distance * std::cos(b.angle), b.distance * std::sin(b.angle));
    bool hidden = false;
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(0.1, 0), Eigen::Vector2d(0.21, 0)}) {
      // Entry parameter of the segment 0 -> cell into the circle (c, r).
      const double a = cell.squaredNorm(), bb = -c.dot(cell), cc = c.squaredNorm() - r * r;
      const double disc = bb * bb - a * cc;
      if (disc < 0) continue;
      const double t = (-bb - std::sqrt(disc)) / a;
      if (t >= 0 && t < 1 && zc * (1 - t) <= h) hidden = true;
    }
    const bool seen = std::any_of(heights.begin(), heights.end(), [&](const Rm41Blob& x) {
      return std::abs(x.angle - b.angle) < 1e-12 && std::abs(x.distance - b.distance) < 1e-12;
    });
    EXPECT_EQ(seen, !hidden) << "cell at " << cell.transpose();
  }
}

// ARGoS's e-puck casts its 8 proximity rays from a ring 0.036 m from the centre, evenly spaced
// from pi/16; the controller is told RM 4.1's angles all the same.
TEST(AbstractProximity, RaysLeaveTheSensorRingAtItsOwnAngles) {
  const auto& m = epuck_model();
  const auto arena =
      arena_from("<box x=\"0.3\" y=\"0\" size_x=\"0.01\" size_y=\"0.25\" size_z=\"0.1\"/>");
  ASSERT_TRUE(profile().proximity_ring_start.has_value());
  const double a0 = *profile().proximity_ring_start;
  EXPECT_NEAR(a0, kPi / 16, 1e-15);
  EXPECT_EQ(profile().proximity_ring_radius, 0.036);
  // Heading 0: ray 0 leaves the ring at angle pi/16 and meets the face x = 0.295 after 0.02 m.
  const double d = 0.02;
  const double x0 = 0.295 - (profile().proximity_ring_radius + d) * std::cos(a0);
  auto sim = make(arena, {{x0, 0.0, 0.0}});
  Rm41Input in;
  sim.read(0, in);
  EXPECT_NEAR(in.proximity[0], m.proximity_response(d), 1e-9);
  // The ring is not symmetric about the heading: ray 7 leaves at pi/16 + 7 pi/4 = -3 pi/16
  // (the controller is told -17 degrees), and meets the face after 0.030 m; rays 1 (5 pi/16)
  // and 6 (-7 pi/16) only beyond their 0.05 m.
  const double a7 = a0 + 7 * kPi / 4;
  const double d7 = (0.295 - x0) / std::cos(a7) - profile().proximity_ring_radius;
  EXPECT_NEAR(d7, 0.0300, 1e-4);
  EXPECT_NEAR(in.proximity[7], m.proximity_response(d7), 1e-9);
  EXPECT_EQ(in.proximity[1], 0.0);
  EXPECT_EQ(in.proximity[6], 0.0);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(in.proximity_angle[static_cast<std::size_t>(k)],
              m.proximity_angles[static_cast<std::size_t>(k)]);
  }
}

// A robot driving into a standing one is stopped by it (blocked pushing) instead of shoving it
// at half speed (shared corrections).
TEST(AbstractCollisions, ADrivenRobotDoesNotShoveAStandingOne) {
  const auto arena = arena_from("");
  const double r = profile().body_radius;
  for (const bool blocked : {true, false}) {
    auto sim = make(arena, {{0, 0, 0}, {2 * r + 0.001, 0, 0}}, false, 1,
                    blocked ? profile() : plane_profile());
    for (int k = 0; k < 20; ++k) {
      sim.write(0, {0.12, 0.12, 0});
      sim.write(1, {0, 0, 0});
      sim.step();
    }
    const Pose2 a = sim.pose(0), b = sim.pose(1);
    EXPECT_NEAR(b.x - a.x, 2 * r, 1e-9) << blocked;  // touching
    if (blocked) {
      EXPECT_NEAR(b.x, 2 * r + 0.001, 1e-12);  // never moved
    } else {
      EXPECT_GT(b.x, 2 * r + 0.05);  // shoved: half of 20 steps of 12 mm, less the gap
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Missions: determinism and cost

struct MissionRun {
  MissionModel mission;
  world::ArenaModel arena;
};

MissionRun lit_mission(const std::string& name, std::uint64_t seed) {
  MissionRun r;
  const std::string file = models_dir() + "/missions/" + name + ".xml";
  r.mission = load_mission_model(core::ModelDocument::load_file(file));
  const auto arena =
      world::load_arena_model(core::ModelDocument::load_file(r.mission.scenario.arena_file));
  r.arena = lit_arena(r.mission, draw_events(r.mission, arena, seed), arena);
  return r;
}

// docs/original.md §3's example: explore; to blue laying a thick trail; stop laying.
const char* kExampleFsm =
    "--nstates 3 --s0 0 --rwm0 20 --phe0 0 --n0 2 --n0x0 0 --c0x0 5 --p0x0 0.9 --l0x0 3 "
    "--f0x0 1 --n0x1 1 --c0x1 6 --p0x1 0.5 --f0x1 0 --s1 2 --clr1 3 --fov1 1 --vel1 1.0 "
    "--phe1 2 --n1 1 --n1x0 1 --c1x0 0 --p1x0 0.8 --s2 1 --phe2 2 --n2 1 --n2x0 0 --c2x0 4 "
    "--p2x0 0.05";

struct RunResult {
  std::vector<Pose2> poses;
  double area = 0.0;
  long blobs = 0;
  int warnings = 0;
  bool inside = true;
  double seconds = 0.0;
};

RunResult run_mission(const std::string& fsm, std::uint64_t seed, int steps) {
  const auto m = lit_mission("decision-making", seed);
  const int n = m.mission.scenario.robots;
  AbstractSimulation sim(profile(), epuck_model(), m.arena, m.mission.scenario.start, n, seed,
                         /*noise=*/true);
  std::vector<std::unique_ptr<Controller>> controllers;
  for (int i = 0; i < n; ++i) {
    controllers.push_back(std::make_unique<FsmController>(
        parse_fsm(fsm), core::RandomStream(seed, "robot/" + std::to_string(i) + "/controller")));
  }
  RunResult r;
  Rm41Input in;
  Rm41Output out;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < n; ++i) {
      sim.read(i, in);
      r.blobs += static_cast<long>(in.seen_blobs().size());
      controllers[static_cast<std::size_t>(i)]->step(in, out);
      sim.write(i, out);
    }
    sim.step();
    for (int i = 0; i < n; ++i) {
      // The octagon's side walls' inner faces are at |x| = 0.56, the end walls' at |y| = 0.805.
      const auto p = sim.pose(i);
      const double r_body = profile().body_radius;
      if (std::abs(p.x) > 0.56 - r_body + 1e-3 || std::abs(p.y) > 0.805 - r_body + 1e-3) {
        r.inside = false;
      }
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int i = 0; i < n; ++i) r.poses.push_back(sim.pose(i));
  r.area = sim.floor_coloured_area();
  r.warnings = sim.warnings();
  return r;
}

std::vector<std::uint64_t> bits(const std::vector<Pose2>& poses) {
  std::vector<std::uint64_t> b;
  for (const auto& p : poses) {
    b.push_back(std::bit_cast<std::uint64_t>(p.x));
    b.push_back(std::bit_cast<std::uint64_t>(p.y));
    b.push_back(std::bit_cast<std::uint64_t>(p.yaw));
  }
  return b;
}

TEST(AbstractDeterminism, SameSeedSameRunBitForBit) {
  const auto a = run_mission(kExampleFsm, 11, 600);
  const auto b = run_mission(kExampleFsm, 11, 600);
  EXPECT_EQ(bits(a.poses), bits(b.poses));
  EXPECT_EQ(a.area, b.area);
  EXPECT_EQ(a.blobs, b.blobs);
  const auto c = run_mission(kExampleFsm, 12, 600);
  EXPECT_NE(bits(a.poses), bits(c.poses));
}

TEST(AbstractDeterminism, NoiseAloneMakesSeedsDiffer) {
  // Same start poses and open-loop commands: only the sensor and wheel noise streams differ.
  const auto arena = arena_from("");
  auto a = make(arena, {{0, 0, 0}, {0.3, 0.3, 1}}, true, 1);
  auto b = make(arena, {{0, 0, 0}, {0.3, 0.3, 1}}, true, 2);
  drive(a, 50, 0.1, 0.08);
  drive(b, 50, 0.1, 0.08);
  auto a2 = make(arena, {{0, 0, 0}, {0.3, 0.3, 1}}, true, 1);
  drive(a2, 50, 0.1, 0.08);
  EXPECT_NE(a.pose(0).x, b.pose(0).x);
  EXPECT_EQ(a.pose(0).x, a2.pose(0).x);
  EXPECT_EQ(a.pose(1).yaw, a2.pose(1).yaw);
}

TEST(AbstractMission, EightRobotsFor180SecondsStayInsideTheOctagon) {
  const auto r = run_mission(kExampleFsm, 5, 1800);
  EXPECT_TRUE(r.inside);
  EXPECT_EQ(r.warnings, 0);
  EXPECT_GT(r.blobs, 0);
  // Cost record, not a pass/fail criterion (the machine is shared).
  ::testing::Test::RecordProperty("wall_seconds_8_robots_180_s", std::to_string(r.seconds));
  std::cout << "abstract profile: 8 robots, 180 s (1800 steps), example FSM: " << r.seconds
            << " s wall, " << r.blobs << " blobs read\n";
}

// A module's query (Rm41Input::blobs_for) gives, of its colour and window, exactly the blobs
// seen_blobs() gives, in the same order, whether it is answered from the full scan of the step
// or by a scan of its own that skips the cells outside the window (and, asked for the first
// one, stops there): what makes the queries a speed-up with the same results.
TEST(AbstractMission, BlobQueriesGiveTheBlobsOfTheirWindow) {
  const auto m = lit_mission("decision-making", 4);
  const int n = m.mission.scenario.robots;
  AbstractSimulation sim(profile(), epuck_model(), m.arena, m.mission.scenario.start, n, 4, true);
  std::vector<std::unique_ptr<Controller>> controllers;
  for (int i = 0; i < n; ++i) {
    controllers.push_back(std::make_unique<FsmController>(
        parse_fsm("--nstates 1 --s0 0 --rwm0 20 --phe0 2"),
        core::RandomStream(4, "robot/" + std::to_string(i) + "/controller")));
  }
  const auto in_window = [](const std::vector<Rm41Blob>& blobs, BlobColour colour, bool front) {
    std::vector<std::pair<double, double>> w;
    for (const auto& b : blobs) {
      if (b.colour == colour && epuck::blob_in_window(b, front))
        w.emplace_back(b.angle, b.distance);
    }
    return w;
  };
  const BlobColour colours[] = {BlobColour::kMagenta, BlobColour::kGreen, BlobColour::kBlue,
                                BlobColour::kRed};
  Rm41Input in;
  Rm41Output out;
  long compared = 0, magenta_seen = 0, leds_seen = 0, first_found = 0;
  for (int k = 0; k < 900; ++k) {
    for (int i = 0; i < n; ++i) {
      if (k % 9 == 0) {
        // Queries first (their own scans), then the full blobs, then the queries again (from
        // the step's kept magenta blobs).
        std::vector<std::vector<Rm41Blob>> answers;
        sim.read(i, in);
        for (const auto colour : colours) {
          for (const bool front : {true, false}) {
            for (const bool first : {true, false})
              answers.push_back(in.blobs_for({colour, front, first}));
          }
        }
        const std::vector<Rm41Blob> all = in.seen_blobs();
        std::size_t a = 0;
        for (int pass = 0; pass < 2; ++pass) {
          for (const auto colour : colours) {
            for (const bool front : {true, false}) {
              for (const bool first : {true, false}) {
                const auto expected = in_window(all, colour, front);
                const auto got = in_window(
                    pass == 0 ? answers[a++] : in.blobs_for({colour, front, first}), colour, front);
                if (first) {
                  ASSERT_EQ(got.empty(), expected.empty()) << "step " << k << " robot " << i;
                  if (!got.empty()) {
                    EXPECT_EQ(got.front(), expected.front());
                    ++first_found;
                  }
                } else {
                  ASSERT_EQ(got, expected) << "step " << k << " robot " << i;
                }
                ++compared;
              }
            }
          }
        }
        magenta_seen += static_cast<long>(in_window(all, BlobColour::kMagenta, false).size());
        leds_seen += static_cast<long>(in_window(all, BlobColour::kGreen, false).size() +
                                       in_window(all, BlobColour::kBlue, false).size());
      }
      sim.read(i, in);
      controllers[static_cast<std::size_t>(i)]->step(in, out);
      sim.write(i, out);
    }
    sim.step();
  }
  EXPECT_GT(compared, 10000);
  EXPECT_GT(magenta_seen, 1000) << "the robots laid and saw their trail";
  EXPECT_GT(leds_seen, 50) << "the robots saw lit blocks";
  EXPECT_GT(first_found, 500);
  // A query after the simulation stepped would answer for another step.
  sim.read(0, in);
  sim.step();
  EXPECT_THROW((void)in.blobs_for({BlobColour::kMagenta, false, false}), std::logic_error);
}

TEST(AbstractMission, StartPosesComeFromTheStartRegion) {
  const auto m = lit_mission("decision-making", 3);
  const auto& start = m.mission.scenario.start;
  AbstractSimulation sim(profile(), epuck_model(), m.arena, start, 8, 3, true);
  core::RandomStream placement(3, "start/poses");
  const auto expected = world::place_robots(start, 8, placement);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(sim.pose(i).x, expected[static_cast<std::size_t>(i)].x);
    EXPECT_EQ(sim.pose(i).y, expected[static_cast<std::size_t>(i)].y);
  }
}

TEST(AbstractMission, MisuseIsReported) {
  const auto arena = arena_from("");
  auto sim = make(arena, {{0, 0, 0}});
  EXPECT_THROW(sim.write(0, {0.1, 0.1, 5}), core::UsageError);
  EXPECT_THROW(sim.write(1, {0.1, 0.1, 0}), core::UsageError);
  Rm41Input in;
  EXPECT_THROW(sim.read(-1, in), core::UsageError);
  EXPECT_THROW(AbstractSimulation(profile(), epuck_model(), arena, {}, 2, 1, false,
                                  std::vector<Pose2>{{0, 0, 0}}),
               core::UsageError);
  sim.write(0, {std::nan(""), 0.1, 0});  // a bad number stops the wheel and is counted
  sim.step();
  EXPECT_EQ(sim.warnings(), 1);
  EXPECT_TRUE(std::isfinite(sim.pose(0).x));
}

// ---------------------------------------------------------------------------------------------
// Profile file

std::string profile_error(const std::string& text) {
  try {
    load_abstract_profile(core::ModelDocument::parse(text, "abstract.xml"));
  } catch (const core::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(AbstractProfileFile, ShippedValues) {
  const auto& p = profile();
  EXPECT_EQ(p.body_radius, 0.035);
  EXPECT_EQ(p.wheel_separation, 0.053);
  EXPECT_EQ(p.control_step, 0.1);
  EXPECT_EQ(p.pheromone_pitch, 0.03);
  EXPECT_EQ(p.pheromone_timer, 400);
  EXPECT_EQ(p.thin_stamp_radius, 0.02);
  EXPECT_EQ(p.thick_stamp_radius, 0.045);
  EXPECT_EQ(p.camera_range, 0.335);
  EXPECT_EQ(p.led_positions, (std::vector<double>{-0.25, 0.25}));
  EXPECT_GE(p.collision_iterations, 1);
}

TEST(AbstractProfileFile, MalformedValuesRejectedWithFileAndLine) {
  const std::string t = shipped("profiles/abstract.xml");
  const int pheromone = line_of(t, "<pheromone pitch=\"0.03\"");
  const int camera = line_of(t, "<camera range=");
  std::string bad = std::regex_replace(t, std::regex("pitch=\"0.03\""), "pitch=\"-0.03\"");
  bad = std::regex_replace(bad, std::regex("<camera range=\"0.335\""),
                           "<camera range=\"0.335\" aperture=\"70\"");
  const auto e = profile_error(bad);
  EXPECT_THAT(e, HasSubstr("abstract.xml:" + std::to_string(pheromone) +
                           ": <pheromone> attribute 'pitch' = '-0.03': must be > 0"));
  EXPECT_THAT(e, HasSubstr("abstract.xml:" + std::to_string(camera)));
  EXPECT_THAT(e, HasSubstr("aperture"));

  const auto swapped = profile_error(
      std::regex_replace(t, std::regex("thin_radius=\"0.02\""), "thin_radius=\"0.05\""));
  EXPECT_THAT(swapped, HasSubstr("abstract.xml:" + std::to_string(pheromone) +
                                 ": <pheromone> attribute 'thin_radius'"));
  EXPECT_THAT(
      profile_error(std::regex_replace(t, std::regex("kind=\"abstract\""), "kind=\"physics\"")),
      HasSubstr("'kind'"));
}

}  // namespace
}  // namespace habanero::automode
