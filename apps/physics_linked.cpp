#include "apps/physics_linked.h"

#include "apps/replay.h"
#include "apps/report.h"
#include "apps/run_pictures.h"
#include "sim/physics_sim.h"

namespace habanero::app {

namespace {

std::unique_ptr<automode::SwarmSimulation> make_simulation(const automode::PhysicsSetup& setup,
                                                           const world::ArenaModel& arena,
                                                           const world::StartRegion& start,
                                                           const epuck::SwarmSetup& swarm) {
  return std::make_unique<automode::PhysicsSimulation>(setup, arena, start, swarm);
}

nlohmann::json viewer(const std::string& recording, const ViewerOptions& options) {
  return viewer_json(recording, options);
}

}  // namespace

const PhysicsPlugin& linked_physics_plugin() {
  static const PhysicsPlugin plugin{kPhysicsPluginAbi, &make_simulation, &make_run_pictures,
                                    &run_replay,       &viewer,          &run_report};
  return plugin;
}

}  // namespace habanero::app
