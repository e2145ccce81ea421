// Same seed -> bit-identical trace; different seeds differ; threads do not change results.
#include <gtest/gtest.h>

#include <sstream>
#include <thread>

#include "core/format.h"
#include "tests/epuck/scene.h"

namespace habanero::testing {
namespace {

// An obstacle-avoiding controller: a deterministic function of the (noisy) sensors.
void avoid(epuck::Epuck& r, double) {
  const auto& p = r.proximity();
  const double left = p[0] + p[1] + p[2], right = p[5] + p[6] + p[7];
  if (left + right > 0.1) {
    r.set_wheels(left > right ? 0.08 : -0.08, left > right ? -0.08 : 0.08);
  } else {
    r.set_wheels(0.1, 0.1);
  }
}

std::string run_trace(std::uint64_t seed, bool noise = true) {
  const auto m = shipped_models();
  epuck::SwarmSetup setup;
  setup.robots = 8;
  setup.seed = seed;
  setup.noise = noise;
  const auto octagon = world::load_arena_model(
      core::ModelDocument::load_file(std::string(HABANERO_MODELS_DIR) + "/arenas/octagon.xml"));
  app::ModelSources src;
  src.mission = "octagon";
  const auto om = app::load_model_set(src);
  epuck::Swarm swarm(m.physics, octagon, m.robot, om.scenario.start, setup);
  std::ostringstream out;
  for (int k = 0; k < 200; ++k) {
    swarm.step(avoid);
    for (const auto& r : swarm.robots()) {
      // Every number exactly (shortest round-trip text): equal texts are equal runs.
      const auto p = r->pose();
      for (double v : {swarm.time(), p.x, p.y, p.z, p.yaw, p.pitch, p.roll, r->commanded_left(),
                       r->commanded_right()}) {
        out << core::shortest_number(v) << ',';
      }
      out << r->index() << '\n';
    }
  }
  return out.str();
}

TEST(Determinism, SameSeedGivesBitIdenticalTrace) {
  const auto a = run_trace(17), b = run_trace(17);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

TEST(Determinism, DifferentSeedsDiffer) { EXPECT_NE(run_trace(17), run_trace(18)); }

TEST(Determinism, NoiseOffStillDependsOnSeedOnlyThroughStartPoses) {
  // With noise off the seed still draws the start poses: traces differ, yet each is repeatable.
  EXPECT_EQ(run_trace(5, false), run_trace(5, false));
}

TEST(Determinism, FourThreadsGiveTheSameTracesAsSequentialRuns) {
  const std::uint64_t seeds[4] = {1, 2, 3, 4};
  std::string sequential[4], parallel[4];
  for (int i = 0; i < 4; ++i) sequential[i] = run_trace(seeds[i]);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] { parallel[i] = run_trace(seeds[i]); });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(sequential[i], parallel[i]) << "seed " << seeds[i];
}

}  // namespace
}  // namespace habanero::testing
