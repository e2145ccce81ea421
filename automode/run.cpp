#include "automode/run.h"

#include "core/error.h"

namespace habanero::automode {

RunResult run_mission(SwarmSimulation& sim, const ObjectiveModel& objective_model,
                      const MissionEvents& events, const ControllerFactory& make,
                      std::uint64_t seed, long steps, const StepObserver& observer,
                      const std::atomic<bool>* stop) {
  const int n = sim.robots();
  std::vector<std::unique_ptr<Controller>> controllers;
  for (int i = 0; i < n; ++i) {
    controllers.push_back(
        make(i, core::RandomStream(seed, "robot/" + std::to_string(i) + "/controller")));
  }
  Objective objective(objective_model, events);
  std::vector<Eigen::Vector2d> positions(static_cast<std::size_t>(n));
  auto collect = [&] {
    for (int i = 0; i < n; ++i) positions[static_cast<std::size_t>(i)] = sim.view(i).position;
  };
  collect();
  objective.start(positions);
  Rm41Input in;
  Rm41Output out;
  std::vector<int> states(static_cast<std::size_t>(n), 0);
  for (long k = 0; k < steps; ++k) {
    if (stop && stop->load(std::memory_order_relaxed)) throw core::Interrupted();
    for (int i = 0; i < n; ++i) {
      auto& controller = *controllers[static_cast<std::size_t>(i)];
      sim.read(i, in, controller.reads_blobs());
      out = {};
      controller.step(in, out);
      sim.write(i, out);
      states[static_cast<std::size_t>(i)] = controller.state();
    }
    sim.step();
    collect();
    objective.observe(sim.time(), positions);
    if (observer) observer(sim, states);
  }
  RunResult r;
  r.score = objective.score();
  r.cost = objective.cost();
  r.steps = steps;
  r.warnings = sim.warnings();
  r.floor_coloured_area = sim.floor_coloured_area();
  return r;
}

}  // namespace habanero::automode
