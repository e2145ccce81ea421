#include "sim/physics_sim.h"

#include <stdexcept>
#include <string>

namespace habanero::automode {

PhysicsSimulation::PhysicsSimulation(const PhysicsSetup& s, const world::ArenaModel& arena,
                                     const world::StartRegion& start,
                                     const epuck::SwarmSetup& swarm)
    : swarm_(*s.physics, arena, *s.robot, start, swarm, s.floor,
             epuck::SwarmOptics{s.uv, s.camera}) {
  if (s.cameras && s.camera) swarm_.set_cameras(true);
}

namespace {
BlobColour to_rm41(optics::BlobColour c) {
  switch (c) {
    case optics::BlobColour::kRed: return BlobColour::kRed;
    case optics::BlobColour::kGreen: return BlobColour::kGreen;
    case optics::BlobColour::kBlue: return BlobColour::kBlue;
    case optics::BlobColour::kCyan: return BlobColour::kCyan;
    case optics::BlobColour::kYellow: return BlobColour::kYellow;
    case optics::BlobColour::kMagenta: return BlobColour::kMagenta;
  }
  return BlobColour::kRed;
}
}  // namespace

void PhysicsSimulation::read(int i, Rm41Input& in, bool blobs) {
  const auto& r = *swarm_.robots()[static_cast<std::size_t>(i)];
  in.proximity = r.proximity();
  in.proximity_angle = r.model().proximity_angles;
  in.ground = r.ground();
  in.blobs.clear();
  in.pending = {};
  if (!blobs || !swarm_.cameras()) return;
  // Perceived when a module first reads the blobs in this control step (Rm41Input).
  in.pending.fetch = [](void* context, int robot, double read_time, std::vector<Rm41Blob>& out) {
    auto& swarm = static_cast<PhysicsSimulation*>(context)->swarm_;
    if (swarm.time() != read_time) {
      throw std::logic_error("Rm41Input: blobs of robot " + std::to_string(robot) +
                             " read after the simulation stepped on from the read");
    }
    out.clear();
    for (const auto& b : swarm.blobs(robot)) out.push_back({to_rm41(b.colour), b.angle, b.distance});
  };
  in.pending.context = this;
  in.pending.robot = i;
  in.pending.read_time = swarm_.time();
}

void PhysicsSimulation::write(int i, const Rm41Output& out) {
  auto& r = *swarm_.robots()[static_cast<std::size_t>(i)];
  r.set_wheels(out.left, out.right);
  r.set_uv(core::uv_trail_of_leds(out.uv_leds));
}

void PhysicsSimulation::step() {
  // Actuators were set by write(); the swarm's control callback has nothing left to do.
  swarm_.step([](epuck::Epuck&, double) {});
}

RobotView PhysicsSimulation::view(int i) const {
  const auto& r = *swarm_.robots()[static_cast<std::size_t>(i)];
  const auto p = r.pose();
  RobotView v;
  v.position = {p.x, p.y};
  v.yaw = p.yaw;
  v.radius = r.model().body_radius;
  v.uv_leds = core::uv_leds(r.uv());
  v.z = p.z;
  v.pitch = p.pitch;
  v.roll = p.roll;
  v.v_left = r.commanded_left();
  v.v_right = r.commanded_right();
  return v;
}

Eigen::Vector3d PhysicsSimulation::floor_rgb(const Eigen::Vector2d& p) const {
  return swarm_.world().floor_rgb(p, swarm_.time());
}

std::size_t PhysicsSimulation::floor_cells_stored() const {
  const auto* field = swarm_.world().floor_field();
  return field != nullptr ? field->touched_cells() : 0;
}

std::size_t PhysicsSimulation::floor_cells_released() const {
  const auto* field = swarm_.world().floor_field();
  return field != nullptr ? field->released_cells() : 0;
}

}  // namespace habanero::automode
