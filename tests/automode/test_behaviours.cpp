// Behaviour and condition checks in the physics profile: the modules acting on what the
// simulated camera, proximity and ground sensors report (issue: AutoMoDe control software).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/model_set.h"
#include "automode/controller.h"
#include "automode/fsm_string.h"
#include "sim/physics_sim.h"

namespace habanero::automode {
namespace {

struct Scene {
  app::ModelSet models;
  std::unique_ptr<PhysicsSimulation> sim;
};

// The shipped models on an open floor with `boxes` (XML <box> elements) and robots at `poses`.
Scene scene(const std::string& boxes, std::vector<world::Pose2> poses, bool noise = true) {
  Scene s;
  app::ModelSources src;
  s.models = app::load_model_set(src);
  const auto arena = world::load_arena_model(core::ModelDocument::parse(
      "<arena name=\"t\"><floor x_min=\"-2\" x_max=\"2\" y_min=\"-2\" y_max=\"2\" "
      "colour=\"white\"/>" + boxes + "</arena>",
      "behaviour-arena.xml"));
  PhysicsSetup ps{&s.models.physics, &s.models.robot, &s.models.material, &s.models.uv,
                  &s.models.camera, true};
  epuck::SwarmSetup setup;
  setup.robots = static_cast<int>(poses.size());
  setup.poses = std::move(poses);
  setup.noise = noise;
  setup.seed = 3;
  s.sim = std::make_unique<PhysicsSimulation>(ps, arena, s.models.scenario.start, setup);
  return s;
}

FsmController fsm(const std::string& text, std::uint64_t seed = 1) {
  return FsmController(parse_fsm(text), core::RandomStream(seed, "test/controller"));
}

// Steps robot `robot` under `c` (the others stand still) for `steps` control steps.
void run(Scene& s, Controller& c, int steps, int robot = 0) {
  Rm41Input in;
  Rm41Output out;
  for (int k = 0; k < steps; ++k) {
    s.sim->read(robot, in);
    out = {};
    c.step(in, out);
    for (int i = 0; i < s.sim->robots(); ++i) s.sim->write(i, i == robot ? out : Rm41Output{});
    s.sim->step();
  }
}

// Lays a thick trail along y = 0 from x = -0.3 to x = 0.3 with robot 0 (noise-free driving).
void lay_trail(Scene& s) {
  Rm41Output out{0.1, 0.1, 9};
  for (int k = 0; k < 60; ++k) {
    s.sim->write(0, out);
    s.sim->step();
  }
}

const char* kGreenBlock =
    "<box x=\"0.40\" y=\"0\" yaw=\"0\" size_x=\"0.01\" size_y=\"0.25\" size_z=\"0.1\">"
    "<leds colour=\"green\" height=\"0.067\"/></box>";

TEST(Behaviours, GoToColourReachesALitBlock) {
  // The robot starts 25 cm from the block (within RM 4.1's 30 cm) facing sideways;
  // Go-to-Colour (green, omnidirectional).
  auto s = scene(kGreenBlock, {{0.1, 0.0, std::numbers::pi / 2}});
  auto c = fsm("--nstates 1 --s0 2 --clr0 2 --fov0 1 --vel0 1.0 --phe0 0");
  run(s, c, 100);
  const auto p = s.sim->view(0).position;
  // Go-to-Colour balances the block's pull (unit length) against 6 x the proximity vector, so
  // it settles where the front sensors read about 1/6: some 3-4 cm from the face.
  EXPECT_GT(p.x(), 0.40 - 0.005 - 0.035 - 0.05) << "within 5 cm of the block's face";
  EXPECT_LT(std::abs(p.y()), 0.13);
}

TEST(Behaviours, AvoidColourMovesAwayFromALitBlock) {
  auto s = scene(kGreenBlock, {{0.2, 0.0, std::numbers::pi / 2}});
  auto c = fsm("--nstates 1 --s0 3 --clr0 2 --fov0 1 --vel0 1.0 --phe0 0");
  run(s, c, 30);
  EXPECT_LT(s.sim->view(0).position.x(), 0.2 - 0.1) << "at least 10 cm farther from the block";
}

TEST(Behaviours, PheromoneDetectedFiresNearATrailAndNotAwayFromIt) {
  // Robot 0 lays a trail along y = 0; robot 1 watches from 12 cm beside it, robot 2 from 1 m.
  auto s = scene("", {{-0.3, 0.0, 0.0}, {0.0, 0.12, 0.0}, {0.0, 1.0, 0.0}});
  lay_trail(s);
  ConditionSpec detected;
  detected.id = ConditionId::kPheromoneDetected;
  detected.probability = 1.0;
  detected.fov = FieldOfView::kOmnidirectional;
  core::RandomStream random(1, "test");
  Rm41Input near, far;
  s.sim->read(1, near);
  s.sim->read(2, far);
  EXPECT_TRUE(condition_fires(detected, near, random));
  EXPECT_FALSE(condition_fires(detected, far, random));
  // The magenta blobs the near robot sees lie towards the trail (its right, y < 0.12).
  int towards = 0, total = 0;
  for (const auto& b : near.seen_blobs()) {
    if (b.colour != BlobColour::kMagenta) continue;
    ++total;
    towards += std::sin(b.angle) < 0;
  }
  EXPECT_GT(total, 0);
  EXPECT_EQ(towards, total);
}

TEST(Behaviours, AvoidPheromoneMovesAwayFromATrail) {
  auto s = scene("", {{-0.3, 0.0, 0.0}, {0.0, 0.10, 0.0}});
  lay_trail(s);
  // Robot 1, 10 cm beside the trail, now runs Avoid-Pheromone (omnidirectional).
  auto c = fsm("--nstates 1 --s0 6 --fov0 1 --vel0 1.0 --phe0 0");
  run(s, c, 30, 1);
  EXPECT_GT(s.sim->view(1).position.y(), 0.10 + 0.10) << "10 cm farther from the trail";
}

TEST(Behaviours, GoToPheromoneApproachesATrail) {
  auto s = scene("", {{-0.3, 0.0, 0.0}, {0.0, 0.20, std::numbers::pi}});
  lay_trail(s);
  auto c = fsm("--nstates 1 --s0 5 --fov0 1 --vel0 1.0 --phe0 0");
  double closest = 1;
  for (int k = 0; k < 30; ++k) {
    run(s, c, 1, 1);
    closest = std::min(closest, std::abs(s.sim->view(1).position.y()));
  }
  EXPECT_LT(closest, 0.05) << "reaches the trail";
}

TEST(Behaviours, ExplorationTurnsAwayFromWalls) {
  const char* wall =
      "<box x=\"0.30\" y=\"0\" size_x=\"0.01\" size_y=\"2\" size_z=\"0.1\"/>";
  auto s = scene(wall, {{0.0, 0.0, 0.0}});
  auto c = fsm("--nstates 1 --s0 0 --rwm0 50 --phe0 0");
  double max_x = -1;
  for (int k = 0; k < 200; ++k) {
    run(s, c, 1);
    max_x = std::max(max_x, s.sim->view(0).position.x());
  }
  // It came to the wall, turned, and left: never pressed on it, not at it at the end.
  EXPECT_GT(max_x, 0.30 - 0.005 - 0.035 - 0.05);
  EXPECT_LT(max_x, 0.30 - 0.005 - 0.035 + 0.0005);
  EXPECT_LT(s.sim->view(0).position.x(), max_x - 0.05);
}

TEST(Behaviours, StopStandsStillAndLaysItsTrail) {
  auto s = scene("", {{0.0, 0.0, 0.0}});
  auto c = fsm("--nstates 1 --s0 1 --phe0 2");
  run(s, c, 20);
  const auto v = s.sim->view(0);
  EXPECT_LT(v.position.norm(), 0.001);
  EXPECT_EQ(v.uv_leds, 9);
  EXPECT_GT(s.sim->floor_coloured_area(), 0.0);
}

}  // namespace
}  // namespace habanero::automode
