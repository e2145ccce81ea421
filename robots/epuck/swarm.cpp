#include "robots/epuck/swarm.h"

#include <cmath>

#include "core/error.h"

namespace habanero::epuck {

Swarm::Swarm(const world::PhysicsModel& physics, const world::ArenaModel& arena,
             const EpuckModel& robot, const world::StartRegion& start, const SwarmSetup& setup,
             const photochromic::PhotochromicMaterial* floor)
    : world_(std::make_unique<world::World>(physics, arena, floor)) {
  if (physics.contact_margin < 2 * robot.max_speed * physics.substep) {
    throw core::ModelError("physics contact margin " + std::to_string(physics.contact_margin) +
                           " m is below the gap two robots at full speed close in one sub-step (" +
                           std::to_string(2 * robot.max_speed * physics.substep) +
                           " m = 2 x max_speed x substep): raise physics.contact.margin");
  }
  std::vector<world::Pose2> poses = setup.poses;
  if (poses.empty()) {
    core::RandomStream placement(setup.seed, "start/poses");
    poses = world::place_robots(start, setup.robots, placement);
    if (setup.pose0) poses[0] = *setup.pose0;
  } else if (static_cast<int>(poses.size()) != setup.robots) {
    throw core::UsageError("start poses given for " + std::to_string(poses.size()) +
                           " robots, expected " + std::to_string(setup.robots));
  }
  robots_.reserve(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    robots_.push_back(std::make_unique<Epuck>(*world_, robot, static_cast<int>(i), poses[i],
                                              setup.seed, setup.noise));
  }
  for (auto& r : robots_) r->sense();
}

void Swarm::step(const ControlFn& control) {
  const double t = time();
  for (auto& r : robots_) {
    control(*r, t);
    r->apply_motors();
  }
  const int n = world_->physics().substeps_per_control_step();
  for (int k = 0; k < n; ++k) world_->substep();
  ++steps_;
  check_state();
  for (auto& r : robots_) r->sense();
}

void Swarm::check_state() {
  for (auto& r : robots_) {
    const dReal* p = dBodyGetPosition(r->chassis());
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      world_->warn("robot " + std::to_string(r->index()) + ": non-finite position");
    }
  }
}

}  // namespace habanero::epuck
