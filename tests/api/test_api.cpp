// The library front end through its public header only (this test links Habanero::habanero and
// sees nothing but include/habanero/habanero.h): the same results as the command line's layers,
// determinism, the manual stepping loop against kinematics, images, and errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <habanero/habanero.h>

#include <cmath>
#include <string>

namespace {

using ::testing::HasSubstr;

const char* kExploration = "--nstates 1 --s0 0 --rwm0 50 --phe0 0";

TEST(Api, SameSeedSameResultAndEvaluateIsThreadIndependent) {
  habanero::Definition d;
  d.mission = "aggregation";
  d.profile = "abstract";
  d.seed = 4;
  const auto a = habanero::run_mission(d, kExploration);
  const auto b = habanero::run_mission(d, kExploration);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.steps, 1800);
  const auto one = habanero::evaluate(d, kExploration, {3, 4, 5}, 1);
  const auto two = habanero::evaluate(d, kExploration, {3, 4, 5}, 2);
  ASSERT_EQ(one.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(one[k].score, two[k].score) << k;
  EXPECT_EQ(one[1].score, a.score) << "evaluate's seed 4 is run_mission's";
  EXPECT_NE(one[0].score, one[1].score);
}

TEST(Api, RecordedTrajectoryHasEveryStepAndRobot) {
  habanero::Definition d;
  d.mission = "aggregation";
  d.profile = "abstract";
  d.duration = 5;
  const auto r = habanero::run_mission(d, "random-walk", true);
  ASSERT_EQ(r.trajectory.size(), 51u) << "the start and 50 steps";
  EXPECT_EQ(r.trajectory.front().size(), 8u);
}

TEST(Api, SteppedRobotFollowsItsWheelsInBothProfiles) {
  for (const char* profile : {"physics", "abstract"}) {
    habanero::Definition d;
    d.profile = profile;
    d.robots = 1;
    d.noise = false;
    habanero::Simulation sim(d);
    const auto start = sim.pose(0);
    for (int k = 0; k < 50; ++k) {
      sim.set_wheels(0, 0.1, 0.1);
      sim.step();
    }
    const auto end = sim.pose(0);
    EXPECT_NEAR(sim.time(), 5.0, 1e-9);
    EXPECT_NEAR(std::hypot(end.x - start.x, end.y - start.y), 0.5, 0.005) << profile;
    EXPECT_NEAR(end.yaw, start.yaw, 0.01) << profile;
  }
}

TEST(Api, LayingRobotColoursTheFloorAndTheCameraSeesIt) {
  habanero::Definition d;
  d.robots = 2;
  d.cameras = true;
  habanero::Simulation sim(d);
  for (int k = 0; k < 30; ++k) {
    sim.set_wheels(0, 0.1, 0.1);
    sim.set_uv(0, 9);
    sim.step();
  }
  EXPECT_GT(sim.coloured_area(), 0.005);
  const auto floor = sim.floor_image(100);
  ASSERT_EQ(floor.rgb.size(), static_cast<std::size_t>(floor.width) * floor.height * 3);
  int magenta = 0;
  for (std::size_t k = 0; k < floor.rgb.size(); k += 3) {
    magenta += floor.rgb[k] > floor.rgb[k + 1] + 40 && floor.rgb[k + 2] > floor.rgb[k + 1] + 40;
  }
  EXPECT_GT(magenta, 20) << "magenta pixels on the floor picture";
  const auto image = sim.camera_image(0);
  EXPECT_GT(image.width, 0);
  EXPECT_EQ(image.rgb.size(), static_cast<std::size_t>(image.width) * image.height * 3);
  const auto s = sim.sensors(0);
  bool trail = false;
  for (const auto& b : s.blobs) trail = trail || b.colour == habanero::Colour::magenta;
  EXPECT_TRUE(trail) << "robot 0 sees its own trail behind it";
}

TEST(Api, ErrorsCarryTheCommandLinesMessages) {
  habanero::Definition d;
  d.mission = "nope";
  try {
    habanero::Simulation sim(d);
    FAIL();
  } catch (const habanero::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown mission 'nope'"));
  }
  habanero::Definition ok;
  try {
    habanero::run_mission(ok, "--nstates 2 --s0 0");
    FAIL();
  } catch (const habanero::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("FSM string"));
  }
  d.mission = "open";
  d.overrides = {"epuck.wheels.radius=-1"};
  EXPECT_THROW(habanero::Simulation{d}, habanero::Error);
  d.overrides.clear();
  d.robots = 2;
  habanero::Simulation sim(d);
  EXPECT_THROW(sim.pose(2), habanero::Error);
  EXPECT_THROW(sim.set_uv(0, 4), habanero::Error);
  EXPECT_THROW(sim.camera_image(0), habanero::Error) << "defined without cameras";
  d.profile = "abstract";
  d.cameras = true;
  habanero::Simulation abstract(d);
  EXPECT_THROW(abstract.camera_image(0), habanero::Error);
  EXPECT_THROW(habanero::evaluate(ok, kExploration, {1}, 0), habanero::Error);
  EXPECT_THROW(habanero::run_mission(ok, "wheels:0.5,0"), habanero::Error);
}

}  // namespace
