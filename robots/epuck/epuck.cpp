#include "robots/epuck/epuck.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace habanero::epuck {

namespace {
std::string stream_name(int index, const char* what) {
  return "robot/" + std::to_string(index) + "/" + what;
}
}  // namespace

Epuck::Epuck(world::World& world, const EpuckModel& model, int index, const world::Pose2& start,
             std::uint64_t seed, bool noise)
    : world_(world),
      model_(model),
      index_(index),
      noise_(noise),
      wheel_random_(seed, stream_name(index, "wheels")),
      proximity_random_(seed, stream_name(index, "proximity")),
      ground_random_(seed, stream_name(index, "ground")),
      ground_filter_(model.ground_window) {
  const auto& m = model_;
  for (int i = 0; i < 8; ++i) {
    proximity_cos_[i] = std::cos(m.proximity_angles[i]);
    proximity_sin_[i] = std::sin(m.proximity_angles[i]);
  }
  dWorldID w = world_.ode_world();
  body_surface_ = {world_.physics().robot_wall_friction, index};
  const bool contact_drive = m.wheel_drive == EpuckModel::WheelDrive::kContact;
  // Each wheel carries half the weight: true for a centre of mass over the axle (com_x = 0, the
  // shipped model); otherwise a skid takes part of it and this bound is too high.
  const double side_grip = m.tyre_friction * m.mass * world_.physics().gravity / 2;
  for (auto& t : tyre_surfaces_) t = {m.tyre_friction, index, false, contact_drive, 0.0, side_grip};
  skid_surface_ = {0.0, index};
  proxy_surface_ = {world_.physics().robot_wall_friction, index, true};

  // Robot frame at the start pose; the chassis body sits at the centre of mass.
  dMatrix3 rot;
  dRFromAxisAndAngle(rot, 0, 0, 1, start.yaw);
  const double c = std::cos(start.yaw), s = std::sin(start.yaw);
  auto at = [&](double fx, double fy, double fz) {
    return Eigen::Vector3d(start.x + c * fx - s * fy, start.y + s * fx + c * fy, fz);
  };

  chassis_ = dBodyCreate(w);
  dMass mass;
  // The contact model has no wheel bodies: the chassis carries the whole mass, at the model's
  // centre of mass, and its inertia gains the wheels' as if they were fixed to it: each a solid
  // sphere of the wheel mass at its axle position (the parallel-axis terms: 10 % of the yaw
  // inertia). What drops out is only that the wheels spin freely of the chassis: the steppers
  // set their speed.
  const double chassis_mass = contact_drive ? m.mass : m.mass - 2 * m.wheel_mass;
  Eigen::Vector3d inertia = m.inertia;
  if (contact_drive) {
    const double own = 0.4 * m.wheel_mass * m.wheel_radius * m.wheel_radius;
    const double y = 0.5 * m.wheel_separation;   // from the centre of mass, either side
    const double z = m.wheel_radius - m.com_height;
    const double x = -m.com_x;
    inertia += 2.0 * Eigen::Vector3d(own + m.wheel_mass * (y * y + z * z),
                                     own + m.wheel_mass * (x * x + z * z),
                                     own + m.wheel_mass * (x * x + y * y));
  }
  dMassSetParameters(&mass, chassis_mass, 0, 0, 0, inertia.x(), inertia.y(), inertia.z(), 0, 0,
                     0);
  dBodySetMass(chassis_, &mass);
  const Eigen::Vector3d com = at(m.com_x, 0, m.com_height);
  dBodySetPosition(chassis_, com.x(), com.y(), com.z());
  dBodySetRotation(chassis_, rot);
  if (m.drive_integration == EpuckModel::DriveIntegration::kArc) {
    // Rotate by exactly omega dt each step (ODE's default first-order update turns short).
    dBodySetFiniteRotationMode(chassis_, 1);
    dBodySetFiniteRotationAxis(chassis_, 0, 0, 0);
  }

  const Eigen::Vector3d body_offset(-m.com_x, 0, m.clearance + m.body_height / 2 - m.com_height);
  body_geom_ = dCreateCylinder(world_.sensor_space(), m.body_radius, m.body_height);
  dGeomSetBody(body_geom_, chassis_);
  dGeomSetOffsetPosition(body_geom_, body_offset.x(), body_offset.y(), body_offset.z());
  dGeomSetData(body_geom_, &body_surface_);
  world_.add_robot_body(index, chassis_, m.body_radius, m.body_height, body_offset,
                        &proxy_surface_);

  for (int k = 0; k < 2; ++k) {
    const double x = k == 0 ? m.skid_front_x : m.skid_back_x;
    skid_geoms_[k] = dCreateSphere(nullptr, m.skid_radius);
    dGeomSetBody(skid_geoms_[k], chassis_);
    dGeomSetOffsetPosition(skid_geoms_[k], x - m.com_x, 0,
                           m.skid_radius + m.skid_clearance - m.com_height);
    dGeomSetData(skid_geoms_[k], &skid_surface_);
    world_.add_floor_geom(skid_geoms_[k]);
  }

  const Eigen::Vector3d axis(-s, c, 0);  // robot +y, the left
  for (int k = 0; k < 2; ++k) {
    const double side = k == 0 ? 0.5 : -0.5;  // left wheel at +y
    if (contact_drive) {
      wheel_geoms_[k] = dCreateSphere(nullptr, m.wheel_radius);
      dGeomSetBody(wheel_geoms_[k], chassis_);
      dGeomSetOffsetPosition(wheel_geoms_[k], -m.com_x, side * m.wheel_separation,
                             m.wheel_radius - m.com_height);
      dGeomSetData(wheel_geoms_[k], &tyre_surfaces_[k]);
      world_.add_floor_geom(wheel_geoms_[k]);
      continue;
    }
    const Eigen::Vector3d p = at(0, side * m.wheel_separation, m.wheel_radius);
    wheels_[k] = dBodyCreate(w);
    dMass wm;
    dMassSetSphereTotal(&wm, m.wheel_mass, m.wheel_radius);
    dBodySetMass(wheels_[k], &wm);
    dBodySetPosition(wheels_[k], p.x(), p.y(), p.z());
    dBodySetRotation(wheels_[k], rot);
    wheel_geoms_[k] = dCreateSphere(nullptr, m.wheel_radius);
    dGeomSetBody(wheel_geoms_[k], wheels_[k]);
    dGeomSetData(wheel_geoms_[k], &tyre_surfaces_[k]);
    world_.add_floor_geom(wheel_geoms_[k]);

    hinges_[k] = dJointCreateHinge(w, nullptr);
    dJointAttach(hinges_[k], wheels_[k], chassis_);
    dJointSetHingeAnchor(hinges_[k], p.x(), p.y(), p.z());
    dJointSetHingeAxis(hinges_[k], axis.x(), axis.y(), axis.z());
    dJointSetHingeParam(hinges_[k], dParamFMax, m.max_torque);
    dJointSetHingeParam(hinges_[k], dParamVel, 0.0);
  }
}

Epuck::~Epuck() {
  // The world may outlive the robot: remove what the robot put into it.
  for (auto g : {body_geom_, skid_geoms_[0], skid_geoms_[1], wheel_geoms_[0], wheel_geoms_[1]}) {
    if (g) dGeomDestroy(g);
  }
  for (auto j : hinges_) {
    if (j) dJointDestroy(j);
  }
  for (auto b : {chassis_, wheels_[0], wheels_[1]}) {
    if (b) dBodyDestroy(b);
  }
}

void Epuck::set_wheels(double left, double right) {
  const double lim = model_.command_limit;
  cmd_left_ = std::isfinite(left) ? std::clamp(left, -lim, lim) : 0.0;
  cmd_right_ = std::isfinite(right) ? std::clamp(right, -lim, lim) : 0.0;
}

void Epuck::apply_motors() {
  const auto& m = model_;
  const double cmd[2] = {cmd_left_, cmd_right_};
  // The motors' lag (EpuckModel::motor_time_constant) is solved exactly over the control step:
  // each wheel's speed u approaches its target w as w + (u0 - w) e^{-t/tau}, the drive takes
  // its mean over the step (so the distance and the turn over the step are exact) and u runs on
  // into the next step. Without lag u = w, as before the lag existed.
  const double tau = m.motor_time_constant;
  const double dt = world_.physics().control_step;
  const double lag_mean = tau > 0 ? -tau * std::expm1(-dt / tau) / dt : 0.0;  // ∫e^{-t/τ}/dt
  const double lag_decay = tau > 0 ? std::exp(-dt / tau) : 0.0;
  double target[2], gap[2], mean[2];
  for (int k = 0; k < 2; ++k) {
    double v = cmd[k];
    // RM 4.1: v += v N(0, sigma). Both streams advance every step whatever the command, so
    // the sequence of numbers does not depend on the controller's choices.
    if (noise_ && m.wheel_noise > 0) v += v * m.wheel_noise * wheel_random_.gaussian();
    // The speed factor turns the commanded rim speed into ground speed; max_speed bounds the
    // ground speed (the contact margin is sized for it, world/physics_model).
    v = std::clamp(v * m.speed_factor, -m.max_speed, m.max_speed);
    target[k] = v;
    gap[k] = tau > 0 ? wheel_speed_[k] - v : 0.0;
    mean[k] = tau > 0 ? v + gap[k] * lag_mean : v;
    wheel_speed_[k] = tau > 0 ? v + gap[k] * lag_decay : v;
    if (hinges_[k]) {
      dJointSetHingeParam(hinges_[k], dParamVel, mean[k] / m.wheel_radius);
    } else {
      tyre_surfaces_[k].drive_speed = mean[k];
    }
  }
  const bool mid = m.drive_integration == EpuckModel::DriveIntegration::kArc;
  if ((m.lateral_slip != 0 || mid) && !hinges_[0]) {
    // Sideways skid -k v omega at the axle, with the mean of v omega over the step: v and
    // omega are each a target plus a gap decaying as e^{-t/tau}. With integration "arc" the
    // sub-step's displacement, along the heading at its start, is turned by half the
    // sub-step's turn with a sideways speed of v x omega x substep / 2 (to first order: the
    // path is then (omega substep)^2 / 6 long, 0.15 % at 1 rad/s and 100 ms).
    const double b = m.wheel_separation;
    const double v = 0.5 * (target[0] + target[1]), w = (target[1] - target[0]) / b;
    double product = v * w;
    if (tau > 0) {
      const double gv = 0.5 * (gap[0] + gap[1]), gw = (gap[1] - gap[0]) / b;
      const double lag_mean2 = -0.5 * tau * std::expm1(-2 * dt / tau) / dt;  // ∫e^{-2t/τ}/dt
      product += (v * gw + w * gv) * lag_mean + gv * gw * lag_mean2;
    }
    const double lateral =
        (-m.lateral_slip + (mid ? 0.5 * world_.physics().substep : 0.0)) * product;
    for (auto& t : tyre_surfaces_) t.lateral_speed = lateral;
  }
}

void Epuck::sense() {
  const auto& m = model_;
  // Rays are cast only when something is within reach; the noise is drawn either way so the
  // stream does not depend on the scene.
  const bool near = world_.anything_within(index_, m.proximity_range);
  for (int i = 0; i < 8; ++i) {
    double d = m.proximity_range;
    if (near) {
      const Eigen::Vector3d dir_robot(proximity_cos_[i], proximity_sin_[i], 0);
      const Eigen::Vector3d origin =
          to_world(Eigen::Vector3d(m.body_radius * dir_robot.x(), m.body_radius * dir_robot.y(),
                                   m.proximity_height));
      d = world_.cast_ray(origin, direction_to_world(dir_robot), m.proximity_range, index_);
    }
    double v = m.proximity_response(d);
    if (noise_ && m.proximity_noise > 0) {
      v = std::clamp(v + proximity_random_.uniform(-m.proximity_noise, m.proximity_noise), 0.0,
                     1.0);
    }
    proximity_[i] = v;
  }

  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d p = to_world({m.ground_positions[j].x(), m.ground_positions[j].y(), 0});
    double v = world_.arena().reflectance_at({p.x(), p.y()});
    if (m.ground_magenta_darkening > 0) {
      v *= 1.0 - m.ground_magenta_darkening * world_.coloured_fraction({p.x(), p.y()}, world_.time());
    }
    if (noise_ && m.ground_noise > 0) {
      v = std::clamp(v + ground_random_.uniform(-m.ground_noise, m.ground_noise), 0.0, 1.0);
    }
    ground_raw_[j] = v;
  }
  ground_filtered_ = ground_filter_.add(ground_raw_, m.ground_majority, m.ground_black, m.ground_white);
}

Eigen::Vector3d Epuck::to_world(const Eigen::Vector3d& p) const {
  // Robot frame origin = centre of mass shifted back by (com_x, 0, com_height).
  const Eigen::Vector3d local(p.x() - model_.com_x, p.y(), p.z() - model_.com_height);
  dVector3 out;
  dBodyGetRelPointPos(chassis_, local.x(), local.y(), local.z(), out);
  return {out[0], out[1], out[2]};
}

Eigen::Vector3d Epuck::direction_to_world(const Eigen::Vector3d& v) const {
  dVector3 out;
  dBodyVectorToWorld(chassis_, v.x(), v.y(), v.z(), out);
  return {out[0], out[1], out[2]};
}

Pose3 Epuck::pose() const {
  // A step asks for the pose several times (the UV path, the scene, the camera): the last
  // answer is kept with the body's position and rotation it came from, and reused while they
  // are bit for bit the same (two atan2 and an asin saved per call).
  const dReal* position = dBodyGetPosition(chassis_);
  const dReal* r = dBodyGetRotation(chassis_);  // row-major 3x4
  std::array<double, 15> key{};
  std::copy(position, position + 3, key.begin());
  std::copy(r, r + 12, key.begin() + 3);
  if (pose_cached_ && std::memcmp(key.data(), pose_key_.data(), sizeof(key)) == 0) return pose_cache_;
  const Eigen::Vector3d o = to_world(Eigen::Vector3d::Zero());
  Pose3 p;
  p.x = o.x();
  p.y = o.y();
  p.z = o.z();
  p.yaw = std::atan2(r[4], r[0]);
  p.pitch = std::asin(std::clamp(-r[8], -1.0, 1.0));
  p.roll = std::atan2(r[9], r[10]);
  pose_key_ = key;
  pose_cache_ = p;
  pose_cached_ = true;
  return p;
}

Eigen::Vector3d Epuck::planar_velocity() const {
  const Eigen::Vector3d o(-model_.com_x, 0, -model_.com_height);
  dVector3 v;
  dBodyGetRelPointVel(chassis_, o.x(), o.y(), o.z(), v);
  const dReal* w = dBodyGetAngularVel(chassis_);
  return {v[0], v[1], w[2]};
}

double Epuck::wheel_rate(int wheel) const {
  return hinges_[wheel] ? dJointGetHingeAngleRate(hinges_[wheel])
                        : tyre_surfaces_[wheel].drive_speed / model_.wheel_radius;
}

}  // namespace habanero::epuck
