#pragma once
// One evaluation of control software in a mission: controllers on every robot of a simulated
// swarm, the objective observed after every control step.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "automode/controller.h"
#include "missions/mission.h"
#include "sim/simulation.h"

namespace habanero::automode {

/// Makes robot i's controller; `random` is its own stream ("robot/<i>/controller").
using ControllerFactory =
    std::function<std::unique_ptr<Controller>(int robot, core::RandomStream random)>;

struct RunResult {
  double score = 0.0;  ///< F, the objective's value
  double cost = 0.0;   ///< what to minimise: F or -F
  long steps = 0;
  /// Numerical problems of the simulation plus the health warnings below.
  int warnings = 0;
  double floor_coloured_area = 0.0;  ///< m^2 at the end
  /// The run's health, watched after every control step: a robot whose pose is not a number,
  /// that is below the floor, tipped over, off the arena's floor, or that moved further in one
  /// step than any e-puck can. Each kind is reported once per robot, at its first occurrence:
  /// "t = 12.3 s: robot 4: tipped over (pitch 35.1 deg, roll 0.2 deg)".
  std::vector<std::string> health;
};

/// Limits of the health watch (RunResult::health).
struct HealthLimits {
  double below_floor = 0.01;   ///< m below the floor plane
  double tilt = 0.5;           ///< rad of pitch or roll (29 degrees; a driving e-puck: 0.4)
  double off_floor = 0.05;     ///< m beyond the floor's extent
  double speed = 0.5;          ///< m/s: no e-puck moves this fast (0.129 m/s at full speed)
  double jump_slack = 0.01;    ///< m added to speed x step
};

/// Called after every control step (pictures, traces, recordings) with the controllers' states
/// and the objective's value so far.
using StepObserver =
    std::function<void(const SwarmSimulation&, const std::vector<int>& states, double score)>;

/// Runs `steps` control steps. Throws core::Interrupted when `stop` becomes true.
RunResult run_mission(SwarmSimulation& sim, const ObjectiveModel& objective,
                      const MissionEvents& events, const ControllerFactory& controllers,
                      std::uint64_t seed, long steps, const StepObserver& observer = {},
                      const std::atomic<bool>* stop = nullptr);

}  // namespace habanero::automode
