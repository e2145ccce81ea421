// Proximity and ground sensors of the e-puck (noise off unless stated).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/epuck/scene.h"

namespace habanero::testing {
namespace {

// A wall whose near face is at x = face.
std::string wall_at(double face) {
  return "<arena name=\"wall\"><floor x_min=\"-10\" x_max=\"10\" y_min=\"-10\" y_max=\"10\" "
         "colour=\"white\"/><box x=\"" +
         std::to_string(face + 0.005) +
         "\" y=\"0\" size_x=\"0.01\" size_y=\"2\" size_z=\"0.1\"/></arena>";
}

TEST(Proximity, ReadingsAtOneToFourCentimetresMatchTheResponseCurve) {
  const auto m = shipped_models();
  for (int sensor = 0; sensor < 8; ++sensor) {
    const double a = m.robot.proximity_angles[sensor];
    for (double d : {0.01, 0.02, 0.03, 0.04}) {
      // Turn the robot so that this sensor faces the wall squarely, d from its window.
      auto swarm = make_swarm(m, arena_from(wall_at(m.robot.body_radius + d)), {{0, 0, -a}});
      auto& r = *swarm->robots()[0];
      r.sense();
      const double expected = m.robot.proximity_response(d);
      EXPECT_NEAR(r.proximity()[sensor], expected, 0.02)
          << "sensor " << sensor << " at " << d << " m";
      // The RM 4.1 curve itself (docs/original.md §1).
      EXPECT_NEAR(expected, 298.701 * d * d - 36.8961 * d + 1.08212, 1e-12);
    }
  }
}

TEST(Proximity, TableCurveIsSelectableInTheModelFile) {
  const auto m = shipped_models({"epuck.proximity.curve=table"});
  ASSERT_EQ(m.robot.proximity_curve, epuck::EpuckModel::Curve::kTable);
  EXPECT_NEAR(m.robot.proximity_response(0.01), 0.358, 1e-12);
  EXPECT_NEAR(m.robot.proximity_response(0.015), (0.358 + 0.0938) / 2, 1e-12);
  auto swarm = make_swarm(m, arena_from(wall_at(m.robot.body_radius + 0.02)),
                          {{0, 0, -m.robot.proximity_angles[0]}});
  auto& r = *swarm->robots()[0];
  r.sense();
  EXPECT_NEAR(r.proximity()[0], 0.0938, 0.02);
}

TEST(Proximity, NothingInRangeReadsZeroAndTheRobotNeverSeesItself) {
  const auto m = shipped_models();
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0}});
  auto& r = *swarm->robots()[0];
  for (int k = 0; k < 100; ++k) {
    swarm->step(constant_wheels(k < 50 ? 0.12 : 0.05, k < 50 ? 0.12 : -0.05));
    for (int i = 0; i < 8; ++i) ASSERT_EQ(r.proximity()[i], 0.0) << "sensor " << i;
  }
}

TEST(Proximity, AnotherRobotIsSensed) {
  const auto m = shipped_models();
  // Robot 1 two centimetres in front of robot 0's sensor 0.
  const double a = m.robot.proximity_angles[0];
  const double gap = 0.02, rr = m.robot.body_radius;
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, -a}, {rr + gap + rr, 0, 0}});
  auto& r = *swarm->robots()[0];
  r.sense();
  // The sensor's ray leaves the body at (rr, 0) towards +x and meets the other cylinder at gap.
  EXPECT_NEAR(r.proximity()[0], m.robot.proximity_response(gap), 0.02);
}

TEST(Proximity, NoiseIsUniformWithinItsHalfWidth) {
  const auto m = shipped_models();
  auto swarm = make_swarm(m, arena_from(wall_at(m.robot.body_radius + 0.02)),
                          {{0, 0, -m.robot.proximity_angles[0]}}, /*noise=*/true, 5);
  auto& r = *swarm->robots()[0];
  const double clean = m.robot.proximity_response(0.02);
  double lo = 1, hi = 0, sum = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    r.sense();
    const double v = r.proximity()[0];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
  }
  EXPECT_GE(lo, clean - 0.05 - 1e-12);
  EXPECT_LE(hi, clean + 0.05 + 1e-12);
  EXPECT_LT(lo, clean - 0.045);
  EXPECT_GT(hi, clean + 0.045);
  EXPECT_NEAR(sum / n, clean, 0.003);
}

constexpr const char* kPatchedFloor =
    "<arena name=\"patches\"><floor x_min=\"-10\" x_max=\"10\" y_min=\"-10\" y_max=\"10\" "
    "colour=\"white\"/>"
    "<patch shape=\"disc\" colour=\"black\" x=\"1\" y=\"0\" radius=\"0.1\"/>"
    "<patch shape=\"polygon\" colour=\"grey\"><vertex x=\"1.9\" y=\"-0.1\"/>"
    "<vertex x=\"2.1\" y=\"-0.1\"/><vertex x=\"2.1\" y=\"0.1\"/><vertex x=\"1.9\" y=\"0.1\"/>"
    "</patch></arena>";

void expect_ground(bool noise) {
  const auto m = shipped_models();
  // Ground sensors are 3 cm ahead: place each robot so they sit over the patch centre.
  auto swarm = make_swarm(m, arena_from(kPatchedFloor),
                          {{0.97, 0, 0}, {1.97, 0, 0}, {2.97, 0, 0}}, noise, 3);
  for (int k = 0; k < 10; ++k) swarm->step(constant_wheels(0, 0));
  const double expected[3] = {0.0, 0.5, 1.0};
  for (int i = 0; i < 3; ++i) {
    const auto& r = *swarm->robots()[i];
    EXPECT_EQ(r.ground(), expected[i]) << "robot " << i << (noise ? " (noise on)" : "");
    for (double v : r.ground_raw()) EXPECT_NEAR(v, expected[i], noise ? 0.05 + 1e-12 : 1e-12);
  }
}

TEST(Ground, RM41ValuesOverBlackGreyWhite) { expect_ground(false); }
TEST(Ground, RM41ValuesOverBlackGreyWhiteWithNoise) { expect_ground(true); }

TEST(Ground, MajorityFilterNeedsMoreThanTenOfFifteen) {
  const auto m = shipped_models();
  // Start over white (history padded with white), then stand on black: the filter turns black
  // only once more than 10 of the 15 values are black, i.e. on the 4th black reading, and
  // is grey in between.
  auto swarm = make_swarm(m, arena_from(kPatchedFloor), {{0.97, 0, 0}});
  auto& r = *swarm->robots()[0];
  // The constructor took one black reading already (sense at t = 0): 3 black, 12 white.
  EXPECT_EQ(r.ground(), 1.0);
  swarm->step(constant_wheels(0, 0));  // 6 black, 9 white: neither majority
  EXPECT_EQ(r.ground(), 0.5);
  swarm->step(constant_wheels(0, 0));  // 9 black, 6 white
  EXPECT_EQ(r.ground(), 0.5);
  swarm->step(constant_wheels(0, 0));  // 12 black > 10
  EXPECT_EQ(r.ground(), 0.0);
}

}  // namespace
}  // namespace habanero::testing
