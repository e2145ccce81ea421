#pragma once
// A swarm of e-pucks in one world, advanced by the tick of architecture.md: control, physics
// sub-steps, sensing. Controllers are callbacks so that this layer knows nothing of automode.
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "robots/epuck/epuck.h"
#include "world/scenario.h"

namespace habanero::epuck {

struct SwarmSetup {
  int robots = 1;
  std::uint64_t seed = 1;
  bool noise = true;
  /// Overrides robot 0's start pose.
  std::optional<world::Pose2> pose0;
  /// Overrides every start pose (tests, scripted scenes); size must equal `robots`.
  std::vector<world::Pose2> poses;
};

/// Reads robot's sensors and sets its actuators for the coming control step; t is the time at
/// the start of the step, seconds.
using ControlFn = std::function<void(Epuck& robot, double t)>;

class Swarm {
 public:
  /// `floor`: the photochromic coating (nullptr: the floor never colours).
  Swarm(const world::PhysicsModel& physics, const world::ArenaModel& arena,
        const EpuckModel& robot, const world::StartRegion& start, const SwarmSetup& setup,
        const photochromic::PhotochromicMaterial* floor = nullptr);

  world::World& world() { return *world_; }
  const world::World& world() const { return *world_; }
  std::vector<std::unique_ptr<Epuck>>& robots() { return robots_; }
  const std::vector<std::unique_ptr<Epuck>>& robots() const { return robots_; }

  /// One control step: control, physics sub-steps, sensing, checks for numerical trouble.
  void step(const ControlFn& control);
  long steps() const { return steps_; }
  double time() const { return static_cast<double>(steps_) * world_->physics().control_step; }

 private:
  void check_state();
  std::unique_ptr<world::World> world_;
  std::vector<std::unique_ptr<Epuck>> robots_;
  long steps_ = 0;
};

}  // namespace habanero::epuck
