#pragma once
// Small scenes for e-puck tests: the shipped physics and robot models with an arena given inline.
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "sim/model_set.h"
#include "core/model.h"
#include "robots/epuck/swarm.h"

namespace habanero::testing {

inline app::ModelSet shipped_models(std::vector<std::string> overrides = {}) {
  app::ModelSources sources;
  sources.overrides = std::move(overrides);
  return app::load_model_set(sources);
}

inline world::ArenaModel arena_from(const std::string& xml) {
  return world::load_arena_model(core::ModelDocument::parse(xml, "test-arena.xml"));
}

inline const char* kOpenFloor =
    "<arena name=\"test\"><floor x_min=\"-10\" x_max=\"10\" y_min=\"-10\" y_max=\"10\" "
    "colour=\"white\"/></arena>";

/// A swarm with given start poses in `arena`, noise off unless asked.
inline std::unique_ptr<epuck::Swarm> make_swarm(const app::ModelSet& m,
                                                const world::ArenaModel& arena,
                                                std::vector<world::Pose2> poses,
                                                bool noise = false, std::uint64_t seed = 1) {
  epuck::SwarmSetup setup;
  setup.robots = static_cast<int>(poses.size());
  setup.poses = std::move(poses);
  setup.noise = noise;
  setup.seed = seed;
  return std::make_unique<epuck::Swarm>(m.physics, arena, m.robot, m.scenario.start, setup);
}

inline epuck::ControlFn constant_wheels(double l, double r) {
  return [l, r](epuck::Epuck& e, double) { e.set_wheels(l, r); };
}

inline double wrap_angle(double a) {
  return std::remainder(a, 2 * std::numbers::pi);
}

}  // namespace habanero::testing
