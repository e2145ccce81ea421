#pragma once
// One evaluation of control software in a mission: controllers on every robot of a simulated
// swarm, the objective observed after every control step.
#include <atomic>
#include <functional>
#include <memory>

#include "automode/controller.h"
#include "automode/mission.h"
#include "automode/simulation.h"

namespace habanero::automode {

/// Makes robot i's controller; `random` is its own stream ("robot/<i>/controller").
using ControllerFactory =
    std::function<std::unique_ptr<Controller>(int robot, core::RandomStream random)>;

struct RunResult {
  double score = 0.0;  ///< F, the objective's value
  double cost = 0.0;   ///< what to minimise: F or -F
  long steps = 0;
  int warnings = 0;
  double floor_coloured_area = 0.0;  ///< m^2 at the end
};

/// Called after every control step (pictures, traces); the controllers' states are given.
using StepObserver = std::function<void(const SwarmSimulation&, const std::vector<int>& states)>;

/// Runs `steps` control steps. Throws core::Interrupted when `stop` becomes true.
RunResult run_mission(SwarmSimulation& sim, const ObjectiveModel& objective,
                      const MissionEvents& events, const ControllerFactory& controllers,
                      std::uint64_t seed, long steps, const StepObserver& observer = {},
                      const std::atomic<bool>* stop = nullptr);

}  // namespace habanero::automode
