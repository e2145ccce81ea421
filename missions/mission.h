#pragma once
// Missions (docs/original.md §5): a scenario (arena, robots, duration, start region), lit blocks
// with their schedules, and an objective function. Loaded from models/missions/*.xml.
#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/model.h"
#include "world/arena.h"
#include "world/scenario.h"

namespace habanero::automode {

enum class Sense { kMinimise, kMaximise };

const char* to_string(Sense s);

/// Axis-aligned region of the floor (bounds may be infinite), metres.
struct Region {
  double x_min = -1e300, x_max = 1e300, y_min = -1e300, y_max = 1e300;
  /// Decision making: I_i for a robot inside (1 green, 2 blue).
  double weight = 1.0;
  bool contains(const Eigen::Vector2d& p) const {
    return p.x() >= x_min && p.x() <= x_max && p.y() >= y_min && p.y() <= y_max;
  }
};

/// Blocks lit in one colour from the start, switched off at a time drawn per run from
/// U[off_min, off_max] (never, when absent).
struct LightGroup {
  std::vector<std::string> blocks;
  world::LedColour colour = world::LedColour::kOff;
  bool switches_off = false;
  double off_min = 0.0, off_max = 0.0;  ///< s
};

/// STOP: one block drawn per run among `candidates` (all blocks when empty) turns `colour` at a
/// time drawn from U[at_min, at_max]; that time is the mission's event t̄.
struct RandomLight {
  std::vector<std::string> candidates;
  world::LedColour colour = world::LedColour::kBlue;
  double at_min = 0.0, at_max = 0.0;  ///< s
};

struct ObjectiveModel {
  /// The <objective kind> of the mission file, a key of the objective registry
  /// (missions/objective.h); "none" for a mission without objective.
  std::string kind = "none";
  Sense sense = Sense::kMinimise;
  /// Decision making: the weighted regions; rendezvous: the "in" region (first).
  std::vector<Region> regions;
  /// Aggregation: divide the sum of pair distances by the number of pairs (the paper's "mean
  /// pairwise distance", default) or by N as the original loop function does (legacy).
  bool legacy_normalisation = false;
  /// STOP: a robot moved if it was displaced more than this since the previous step, m.
  double moving_threshold = 0.0005;
  /// Further numbers of a registered kind's own (its reader fills them).
  std::map<std::string, double> parameters;
};

struct MissionModel {
  world::ScenarioModel scenario;
  std::vector<LightGroup> lights;
  std::optional<RandomLight> random_light;
  ObjectiveModel objective;
};

/// Loads a whole mission file (scenario, lights, objective), reporting every problem.
MissionModel load_mission_model(const core::ModelDocument& document);

/// What a run's seed decides about the mission: switch-off times, STOP's block and time.
struct MissionEvents {
  std::vector<double> lights_off;  ///< per light group, s (infinity: stays on)
  int stop_block = -1;             ///< index into the arena's boxes
  double event_time = 1e300;       ///< STOP's t̄, s
};

MissionEvents draw_events(const MissionModel& mission, const world::ArenaModel& arena,
                          std::uint64_t seed);

/// The arena with the mission's lights and this run's schedule written into its blocks.
/// Throws ModelError naming an unknown block.
world::ArenaModel lit_arena(const MissionModel& mission, const MissionEvents& events,
                            world::ArenaModel arena);

/// One kind of objective function over a run (missions/objective.h registers them).
class ObjectiveFunction {
 public:
  virtual ~ObjectiveFunction() = default;
  /// Positions at t = 0, before the first control step.
  virtual void start(const std::vector<Eigen::Vector2d>& positions) { (void)positions; }
  /// Positions of every robot at the end of the control step that ended at time t.
  virtual void observe(double t, const std::vector<Eigen::Vector2d>& positions) = 0;
  /// The objective's value F.
  virtual double score() const = 0;
};

/// Accumulates the mission's objective over a run: the registered function of its kind.
/// observe() after every control step.
class Objective {
 public:
  /// Throws core::ModelError for a kind no objective is registered under.
  Objective(const ObjectiveModel& model, const MissionEvents& events);
  void start(const std::vector<Eigen::Vector2d>& positions) { function_->start(positions); }
  void observe(double t, const std::vector<Eigen::Vector2d>& positions) {
    function_->observe(t, positions);
  }
  /// The objective's value F (to be minimised or maximised as model().sense says).
  double score() const { return function_->score(); }
  /// The value to minimise: F or -F (what irace reads).
  double cost() const { return model_.sense == Sense::kMinimise ? score() : -score(); }
  const ObjectiveModel& model() const { return model_; }

 private:
  ObjectiveModel model_;
  std::unique_ptr<ObjectiveFunction> function_;
};

}  // namespace habanero::automode
