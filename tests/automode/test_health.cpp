// The run's health watch (sim/run.cpp): every kind of trouble a simulation can get into is
// reported once per robot, with the time and the robot, and counted in the run's warnings. A
// scripted simulation gives the poses, so each rule is tested on its own.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "sim/run.h"

namespace habanero::automode {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

// Two robots on a 2 x 2 m floor; robot 1 sits still at the origin, robot 0 follows `pose(t)`.
class ScriptedSim : public SwarmSimulation {
 public:
  explicit ScriptedSim(std::function<RobotView(double)> pose) : pose_(std::move(pose)) {
    arena_.name = "scripted";
    arena_.floor_x_min = arena_.floor_y_min = -1.0;
    arena_.floor_x_max = arena_.floor_y_max = 1.0;
  }
  int robots() const override { return 2; }
  void read(int, Rm41Input&, bool) override {}
  void write(int, const Rm41Output&) override {}
  void step() override { t_ += 0.1; }
  double time() const override { return t_; }
  RobotView view(int i) const override { return i == 0 ? pose_(t_) : RobotView{}; }
  const world::ArenaModel& arena() const override { return arena_; }
  Eigen::Vector3d floor_rgb(const Eigen::Vector2d&) const override { return Eigen::Vector3d::Ones(); }
  double floor_coloured_area() const override { return 0.0; }
  int warnings() const override { return 0; }

 private:
  std::function<RobotView(double)> pose_;
  world::ArenaModel arena_;
  double t_ = 0.0;
};

class Idle : public Controller {
 public:
  void step(const Rm41Input&, Rm41Output& out) override { out = {}; }
};

RunResult run(std::function<RobotView(double)> pose, long steps = 50) {
  ScriptedSim sim(std::move(pose));
  return run_mission(sim, ObjectiveModel{}, MissionEvents{},
                     [](int, core::RandomStream) { return std::make_unique<Idle>(); }, 1, steps);
}

// Robot 0 at (x, 0), from t0 on (before: at the origin, level).
std::function<RobotView(double)> after(double t0, std::function<void(RobotView&)> change) {
  return [t0, change](double t) {
    RobotView v;
    v.position = {0.1, 0.0};
    if (t >= t0 - 1e-9) change(v);
    return v;
  };
}

TEST(RunHealth, AHealthyRunHasNoWarnings) {
  const auto r = run([](double t) {
    RobotView v;
    v.position = {-0.5 + 0.1 * t, 0.0};  // 0.1 m/s, within the floor for 5 s
    return v;
  });
  EXPECT_THAT(r.health, IsEmpty());
  EXPECT_EQ(r.warnings, 0);
}

TEST(RunHealth, ABelowTheFloorRobotIsReportedOnceWithTimeAndRobot) {
  const auto r = run(after(2.0, [](RobotView& v) { v.z = -0.02; }));
  ASSERT_THAT(r.health, ElementsAre("t = 2.0 s: robot 0: below the floor (z = -20 mm)"));
  EXPECT_EQ(r.warnings, 1);
  // 1 cm is the tolerance: a robot sunk 5 mm into the floor is not reported.
  EXPECT_THAT(run(after(2.0, [](RobotView& v) { v.z = -0.005; })).health, IsEmpty());
}

TEST(RunHealth, ATippedRobotIsReported) {
  auto r = run(after(1.0, [](RobotView& v) { v.pitch = 0.6; }));
  ASSERT_EQ(r.health.size(), 1u);
  EXPECT_THAT(r.health[0], HasSubstr("t = 1.0 s: robot 0: tipped over (pitch 34.4 deg, roll 0.0 deg)"));
  r = run(after(1.0, [](RobotView& v) { v.roll = -1.0; }));
  ASSERT_EQ(r.health.size(), 1u);
  EXPECT_THAT(r.health[0], HasSubstr("roll -57.3 deg"));
  // A driving e-puck rocks by up to about 0.4 rad: not tipped.
  EXPECT_THAT(run(after(1.0, [](RobotView& v) { v.pitch = 0.4; })).health, IsEmpty());
}

TEST(RunHealth, ARobotOffTheFloorIsReportedWithItsPosition) {
  // Driving out at 0.1 m/s from x = 0.905: off the floor (beyond 1 + 0.05 m) from t = 1.5 s.
  const auto r = run([](double t) {
    RobotView v;
    v.position = {0.905 + 0.1 * t, 0.0};
    return v;
  });
  ASSERT_EQ(r.health.size(), 1u);
  EXPECT_THAT(r.health[0], HasSubstr("t = 1.5 s: robot 0: off the arena's floor at (1.055, 0) m"));
}

TEST(RunHealth, AJumpFasterThanAnyRobotIsReported) {
  // 0.2 m in one 0.1 s step is 2 m/s, four times the limit.
  const auto r = run(after(3.0, [](RobotView& v) { v.position.x() += 0.2; }));
  ASSERT_EQ(r.health.size(), 1u);
  EXPECT_THAT(r.health[0], HasSubstr("t = 3.0 s: robot 0: moved 0.2 m in one 0.1 s step"));
  EXPECT_THAT(r.health[0], HasSubstr("not physically possible"));
  // Full speed (0.13 m/s) is not a jump.
  const auto fast = run([](double t) {
    RobotView v;
    v.position = {-0.5 + 0.13 * t, 0.0};
    return v;
  });
  EXPECT_THAT(fast.health, IsEmpty());
}

TEST(RunHealth, ANotANumberPoseIsReportedAndNothingElseIsJudged) {
  const auto r = run(after(0.5, [](RobotView& v) {
    v.position.x() = std::numeric_limits<double>::quiet_NaN();
  }));
  ASSERT_THAT(r.health, ElementsAre("t = 0.5 s: robot 0: its pose is not a number"));
  const auto z = run(after(0.5, [](RobotView& v) { v.z = std::numeric_limits<double>::infinity(); }));
  ASSERT_THAT(z.health, ElementsAre("t = 0.5 s: robot 0: its pose is not a number"));
}

TEST(RunHealth, EachKindIsReportedOncePerRobotAndKindsAddUp) {
  // Below the floor and tipped for the rest of the run: two warnings, not one per step.
  const auto r = run(after(1.0, [](RobotView& v) {
    v.z = -0.5;
    v.pitch = 1.2;
  }));
  EXPECT_EQ(r.health.size(), 2u);
  EXPECT_EQ(r.warnings, 2);
}

}  // namespace
}  // namespace habanero::automode
