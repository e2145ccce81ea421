// The default floor seen through the simulated camera: a thick trail fades out of sight about
// 50 s after the UV is switched off (the paper: "returns white in about 50 s").
#include <gtest/gtest.h>

#include <vector>
#include <numbers>

#include "sim/model_set.h"
#include "sim/physics_sim.h"

namespace habanero::automode {
namespace {

TEST(TrailFade, ThickTrailBecomesUndetectableByTheCameraAfter50Seconds) {
  app::ModelSources src;
  const auto models = app::load_model_set(src);
  const auto arena = world::load_arena_model(core::ModelDocument::parse(
      "<arena name=\"t\"><floor x_min=\"-2\" x_max=\"2\" y_min=\"-2\" y_max=\"2\" "
      "colour=\"white\"/></arena>",
      "fade-arena.xml"));
  PhysicsSetup ps{&models.physics, &models.robot, &models.material, &models.uv, &models.camera,
                  true};
  epuck::SwarmSetup setup;
  setup.robots = 2;
  // Robot 0 lays a thick trail along y = 0 at 0.1 m/s for 6 s; robot 1 watches from 15 cm.
  setup.poses = {{-0.3, 0.0, 0.0}, {0.0, 0.15, -std::numbers::pi / 2}};
  setup.noise = true;
  PhysicsSimulation sim(ps, arena, models.scenario.start, setup);
  for (int k = 0; k < 60; ++k) {
    sim.write(0, {0.1, 0.1, 9});
    sim.write(1, {});
    sim.step();
  }
  const double off = sim.time();
  // Robot 0 drives on, out of the watcher's view; the watcher counts, per second, the frames in
  // which its perception reports magenta. With camera noise a fading trail flickers near the
  // threshold, so "detectable" means seen in at least half of a second's 10 frames, as a robot
  // evaluating Pheromone-Detected over a few steps would find it.
  std::vector<int> frames_seen(80, 0);
  Rm41Input in;
  for (int k = 0; k < 800; ++k) {
    sim.write(0, {0.12, 0.12, 0});
    sim.write(1, {});
    sim.step();
    sim.read(1, in);
    bool seen = false;
    for (const auto& b : in.seen_blobs()) seen = seen || b.colour == BlobColour::kMagenta;
    if (seen) ++frames_seen[static_cast<std::size_t>((sim.time() - off - 1e-9) / 1.0)];
  }
  int last_second = -1;
  for (int s = 0; s < 80; ++s) {
    if (frames_seen[static_cast<std::size_t>(s)] >= 5) last_second = s;
  }
  const double undetectable = last_second + 1.0;
  RecordProperty("seconds_detectable_after_uv_off", std::to_string(undetectable));
  EXPECT_GE(frames_seen[0], 9) << "a fresh trail is seen in (almost) every frame";
  EXPECT_GT(undetectable, 45.0);
  EXPECT_LT(undetectable, 55.0);
}

}  // namespace
}  // namespace habanero::automode
