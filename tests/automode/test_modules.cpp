// The modules on synthetic RM 4.1 inputs: the two semantics a profile chooses between
// (ModuleOptions: this project's reading and the original AutoMoDe code's).
#include <gtest/gtest.h>

#include <numbers>

#include "automode/modules.h"
#include "core/model.h"

namespace habanero::automode {
namespace {

Rm41Input clear_input() {
  Rm41Input in;
  in.proximity_angle = rm41_proximity_angles();
  return in;
}

// An obstacle straight ahead: the two front sensors (17 and 343 degrees) read 0.6.
Rm41Input obstacle_ahead() {
  Rm41Input in = clear_input();
  in.proximity[0] = 0.6;
  in.proximity[7] = 0.6;
  return in;
}

BehaviourSpec exploration(int rwm) {
  BehaviourSpec b;
  b.id = BehaviourId::kExploration;
  b.random_walk = rwm;
  return b;
}

ModuleOptions original() {
  ModuleOptions o;
  o.legacy_waggle = true;
  o.pheromone_behaviour_colour = BlobColour::kCyan;
  o.original_exploration = true;
  o.original_goto_without_target = true;
  return o;
}

bool forward(const Rm41Output& out) {
  return out.left == kMaxWheelSpeed && out.right == kMaxWheelSpeed;
}
bool turning(const Rm41Output& out) { return out.left == -out.right && out.left != 0.0; }

// The original: RANDOM_WALK drives forward on the step it sees the obstacle and decides a turn
// of max(N, 1) steps (N ~ U{0..rwm-1}); OBSTACLE_AVOIDANCE turns; then a forward step again.
TEST(ModulesOriginal, ExplorationDrivesForwardOnDetectionThenTurnsAtLeastOnce) {
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    // rwm 1: N is always 0, the original still turns one step.
    Behaviour b(exploration(1), original());
    core::RandomStream random(seed, "test");
    Rm41Output out;
    b.step(obstacle_ahead(), random, out);
    ASSERT_TRUE(forward(out)) << "detection step drives forward";
    b.step(obstacle_ahead(), random, out);
    ASSERT_TRUE(turning(out)) << "then one turning step";
    b.step(obstacle_ahead(), random, out);
    ASSERT_TRUE(forward(out)) << "then a forward step, which detects again";
    b.step(obstacle_ahead(), random, out);
    ASSERT_TRUE(turning(out));
  }
  // The revised reading with rwm 1 never turns (N = 0 steps).
  Behaviour r(exploration(1), ModuleOptions{});
  core::RandomStream random(1, "test");
  for (int k = 0; k < 10; ++k) {
    Rm41Output out;
    r.step(obstacle_ahead(), random, out);
    EXPECT_TRUE(forward(out));
  }
}

TEST(ModulesOriginal, ExplorationTurnLengthsAreMaxOfOneAndUniformDraw) {
  // rwm 4: turn lengths max(N, 1) with N uniform on {0..3}: 1 (N = 0 or 1), 2, 3 with
  // probabilities 1/2, 1/4, 1/4. Counted over many turns with the obstacle always ahead.
  Behaviour b(exploration(4), original());
  core::RandomStream random(7, "test");
  std::array<int, 5> counts{};
  int run = 0, turns = 0;
  Rm41Output out;
  b.step(obstacle_ahead(), random, out);  // first detection
  for (int k = 0; k < 40000; ++k) {
    b.step(obstacle_ahead(), random, out);
    if (turning(out)) {
      ++run;
    } else {
      ASSERT_TRUE(forward(out));
      ASSERT_GE(run, 1);
      ASSERT_LE(run, 3);
      ++counts[static_cast<std::size_t>(run)];
      ++turns;
      run = 0;
    }
  }
  ASSERT_GT(turns, 10000);
  // Binomial standard errors are below 0.005 here; 0.02 is four of them.
  EXPECT_NEAR(counts[1] / static_cast<double>(turns), 0.5, 0.02);
  EXPECT_NEAR(counts[2] / static_cast<double>(turns), 0.25, 0.02);
  EXPECT_NEAR(counts[3] / static_cast<double>(turns), 0.25, 0.02);
}

TEST(ModulesOriginal, PheromoneBehavioursSteerByCyanAndIgnoreMagenta) {
  BehaviourSpec go;
  go.id = BehaviourId::kGoToPheromone;
  go.fov = FieldOfView::kOmnidirectional;
  Rm41Input in = clear_input();
  in.blobs.push_back({BlobColour::kMagenta, std::numbers::pi / 2, 0.1});  // pheromone on the left
  core::RandomStream random(1, "test");
  Rm41Output revised, orig;
  Behaviour(go, ModuleOptions{}).step(in, random, revised);
  Behaviour(go, original()).step(in, random, orig);
  EXPECT_LT(revised.left, revised.right) << "revised: turns toward the magenta blob";
  EXPECT_TRUE(forward(orig)) << "original: sees no cyan, drives straight ahead";
  in.blobs.back().colour = BlobColour::kCyan;
  Behaviour(go, original()).step(in, random, orig);
  EXPECT_LT(orig.left, orig.right) << "original: a cyan blob is its target";

  BehaviourSpec avoid = go;
  avoid.id = BehaviourId::kAvoidPheromone;
  in.blobs.back().colour = BlobColour::kMagenta;
  Behaviour(avoid, ModuleOptions{}).step(in, random, revised);
  Behaviour(avoid, original()).step(in, random, orig);
  EXPECT_GT(revised.left, revised.right) << "revised: turns away from the magenta blob";
  EXPECT_TRUE(forward(orig));
}

TEST(ModulesOriginal, GoToWithoutTargetBendsForwardMotionAroundObstacles) {
  BehaviourSpec go;
  go.id = BehaviourId::kGoToColour;
  go.colour = TargetColour::kBlue;
  go.fov = FieldOfView::kOmnidirectional;
  Rm41Input in = clear_input();
  in.proximity[1] = 0.05;  // a faint obstacle at 50 degrees, on the left
  core::RandomStream random(1, "test");
  Rm41Output revised, orig;
  Behaviour(go, ModuleOptions{}).step(in, random, revised);
  Behaviour(go, original()).step(in, random, orig);
  // Revised: steer along -6 prox, i.e. backwards to the right (t in (pi, 2 pi): left = 1,
  // right = cos t < 0). Original: (1, 0) - 6 prox still points forward, bent to the right.
  EXPECT_LT(revised.right, 0.0);
  EXPECT_EQ(orig.left, kMaxWheelSpeed);
  EXPECT_GT(orig.right, 0.0);
  EXPECT_LT(orig.right, kMaxWheelSpeed);
}

TEST(ModulesOriginal, ProfileElementSelectsEachSemantics) {
  const auto doc = core::ModelDocument::parse(
      "<profile kind=\"physics\"><modules waggle=\"original\" pheromone_behaviours=\"cyan\" "
      "exploration=\"original\" goto_without_target=\"revised\"/></profile>",
      "p.xml");
  core::ModelReader reader(doc);
  const ModuleOptions o = read_module_options(reader.root("profile"));
  EXPECT_TRUE(o.legacy_waggle);
  EXPECT_EQ(o.pheromone_behaviour_colour, BlobColour::kCyan);
  EXPECT_TRUE(o.original_exploration);
  EXPECT_FALSE(o.original_goto_without_target);

  const auto none = core::ModelDocument::parse("<profile kind=\"physics\"/>", "q.xml");
  core::ModelReader r2(none);
  const ModuleOptions d = read_module_options(r2.root("profile"));
  EXPECT_FALSE(d.legacy_waggle);
  EXPECT_EQ(d.pheromone_behaviour_colour, BlobColour::kMagenta);

  const auto bad = core::ModelDocument::parse(
      "<profile kind=\"physics\">\n<modules exploration=\"orignal\"/></profile>", "bad.xml");
  core::ModelReader r3(bad);
  read_module_options(r3.root("profile"));
  try {
    r3.finish();
    ADD_FAILURE() << "accepted";
  } catch (const core::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.xml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be one of: revised, original"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace habanero::automode
