#pragma once
// One run of a mission as the command line asks for it: resolved models, a fidelity profile,
// a controller on every robot, the objective. Shared by simulate, evaluate and the design loop.
#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "sim/model_set.h"
#include "automode/evopheromone.h"
#include "automode/fsm_spec.h"
#include "sim/run.h"
#include "sim/simulation.h"
#include "robots/epuck/epuck.h"

namespace habanero::app {

struct ControllerChoice {
  enum class Kind { kWheels, kFsm, kRandomWalk, kNetwork } kind = Kind::kWheels;
  automode::FsmSpec fsm;
  automode::NeuralNetwork network;
  /// kWheels: constant wheel speeds (m/s) and UV module, on for the first uv_for seconds.
  double left = 0.0, right = 0.0;
  int uv_leds = 0;
  double uv_for = std::numeric_limits<double>::infinity();
  /// kRandomWalk: most control steps of one turn.
  int random_walk_steps = 20;
  /// Module semantics asked for on the command line (--legacy-waggle); combined with the
  /// profile's (ModelSet::modules) by controller_factory.
  automode::ModuleOptions modules;
  bool needs_camera() const { return kind == Kind::kFsm || kind == Kind::kNetwork; }
};

struct RunSetup {
  std::optional<int> robots;
  std::optional<double> duration;
  std::uint64_t seed = 1;
  bool noise = true;
  std::optional<world::Pose2> pose;
  /// Render cameras even if the controller does not need them (camera dumps).
  bool cameras = false;
};

/// The swarm simulation of one run, built for its seed: lights drawn and written into the
/// arena, robots placed.
struct PreparedRun {
  int robots = 0;
  long steps = 0;
  automode::MissionEvents events;
  std::unique_ptr<automode::SwarmSimulation> sim;
  std::string profile;
  /// Possible but suspicious set-ups, e.g. a run that ends before a scheduled mission event.
  std::vector<std::string> warnings;
};

/// Longest run, simulated seconds (10^7 control steps of 0.1 s).
inline constexpr double kMaxDuration = 1e6;

PreparedRun prepare_run(const ModelSet& models, const RunSetup& setup, bool cameras);

/// Controllers for `choice`, their modules with the profile's semantics (ModelSet::modules);
/// --legacy-waggle (choice.modules.legacy_waggle) adds the original Waggle. The wheels
/// controller's UV timer counts the models' control steps.
automode::ControllerFactory controller_factory(const ControllerChoice& choice,
                                               const ModelSet& models);

}  // namespace habanero::app
