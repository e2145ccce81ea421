// Arena model files: LED schedules, floor patches, obstacles, and their errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/epuck/scene.h"
#include "world/arena.h"

namespace habanero::testing {
namespace {

using ::testing::HasSubstr;

TEST(Arena, LedBlocksFollowTheirSchedule) {
  const auto a = arena_from(
      "<arena name=\"a\"><floor x_min=\"-1\" x_max=\"1\" y_min=\"-1\" y_max=\"1\" "
      "colour=\"white\"/>"
      "<box x=\"0\" y=\"0.5\" size_x=\"0.25\" size_y=\"0.01\" size_z=\"0.1\">"
      "<leds colour=\"green\" height=\"0.067\"><switch t=\"70\" colour=\"off\"/>"
      "<switch t=\"90\" colour=\"blue\"/></leds></box></arena>");
  ASSERT_EQ(a.boxes.size(), 1u);
  const auto& b = a.boxes[0];
  EXPECT_TRUE(b.has_leds);
  EXPECT_EQ(b.colour_at(0), world::LedColour::kGreen);
  EXPECT_EQ(b.colour_at(69.99), world::LedColour::kGreen);
  EXPECT_EQ(b.colour_at(70), world::LedColour::kOff);
  EXPECT_EQ(b.colour_at(100), world::LedColour::kBlue);
  EXPECT_DOUBLE_EQ(b.z, 0.05);  // boxes stand on the floor
}

TEST(Arena, ScheduleMustNotGoBackInTime) {
  try {
    arena_from(
        "<arena name=\"a\">\n<floor x_min=\"-1\" x_max=\"1\" y_min=\"-1\" y_max=\"1\" "
        "colour=\"white\"/>\n<box x=\"0\" y=\"0\" size_x=\"1\" size_y=\"1\" size_z=\"1\">\n"
        "<leds colour=\"red\" height=\"0.05\">\n<switch t=\"50\" colour=\"blue\"/>\n"
        "<switch t=\"40\" colour=\"green\"/>\n</leds></box></arena>");
    FAIL() << "accepted";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("test-arena.xml:6: <switch> attribute 't' = '40': switch "
                                    "times must not decrease"));
  }
}

TEST(Arena, BadValuesAreAllReported) {
  try {
    arena_from(
        "<arena name=\"a\">\n<floor x_min=\"1\" x_max=\"-1\" y_min=\"-1\" y_max=\"1\" "
        "colour=\"pink\"/>\n<patch shape=\"square\" colour=\"black\"/>\n"
        "<cylinder x=\"0\" y=\"0\" radius=\"-1\" height=\"0.1\"/>\n</arena>");
    FAIL() << "accepted";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("test-arena.xml:2: <floor> attribute 'x_max' = '-1': must be > x_min"));
    EXPECT_THAT(e.what(), HasSubstr("test-arena.xml:2: <floor> attribute 'colour' = 'pink'"));
    EXPECT_THAT(e.what(), HasSubstr("test-arena.xml:3: <patch> attribute 'shape' = 'square'"));
    EXPECT_THAT(e.what(), HasSubstr("test-arena.xml:4: <cylinder> attribute 'radius' = '-1'"));
  }
}

TEST(Arena, LaterPatchesCoverEarlierOnes) {
  const auto a = arena_from(
      "<arena name=\"a\"><floor x_min=\"-1\" x_max=\"1\" y_min=\"-1\" y_max=\"1\" "
      "colour=\"white\"/><patch shape=\"disc\" colour=\"black\" x=\"0\" y=\"0\" radius=\"0.5\"/>"
      "<patch shape=\"disc\" reflectance=\"0.25\" x=\"0\" y=\"0\" radius=\"0.1\"/></arena>");
  EXPECT_EQ(a.reflectance_at({0.9, 0.9}), 1.0);
  EXPECT_EQ(a.reflectance_at({0.3, 0}), 0.0);
  EXPECT_EQ(a.reflectance_at({0.05, 0}), 0.25);
  EXPECT_EQ(a.reflectance_at({2, 0}), 0.0) << "off the floor";
}

TEST(Arena, CylinderObstacleStopsARobot) {
  const auto m = shipped_models();
  const auto a = arena_from(
      "<arena name=\"a\"><floor x_min=\"-1\" x_max=\"1\" y_min=\"-1\" y_max=\"1\" "
      "colour=\"white\"/><cylinder x=\"0.2\" y=\"0\" radius=\"0.05\" height=\"0.1\"/></arena>");
  auto swarm = make_swarm(m, a, {{0, 0, 0}});
  auto& r = *swarm->robots()[0];
  for (int k = 0; k < 50; ++k) swarm->step(constant_wheels(0.12, 0.12));
  const double gap = 0.2 - 0.05 - m.robot.body_radius - r.pose().x;
  EXPECT_GT(gap, -0.001);
  EXPECT_LT(gap, 0.0005);
  EXPECT_GT(r.proximity()[0], 0.9) << "the obstacle is sensed";
}

}  // namespace
}  // namespace habanero::testing
