#pragma once
// One e-puck in an ODE world: a chassis body at the centre of mass carrying the body cylinder
// and two frictionless skids, and two sphere wheels driven at the steppers' speed. With the
// contact wheel model (the default) the wheels are spheres on the chassis whose floor contacts
// move at the wheel's rim speed; with the hinge model they are bodies on motor hinges with a
// torque limit (EpuckModel::WheelDrive, docs/physics.md). Sensors: 8 IR proximity rays, 3 ground sensors with RM 4.1's
// majority filter. Noise comes from the robot's own named streams.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/random.h"
#include "core/uv_trail.h"
#include "optics/perception_blobs.h"
#include "robots/epuck/epuck_model.h"
#include "robots/epuck/rm41.h"
#include "world/scenario.h"
#include "world/world.h"

namespace habanero::epuck {

/// RM 4.1 UV module: no LEDs, the central 3 (thin trail) or all 9 (thick trail).
using UvMode = core::UvTrail;  // core/uv_trail.h

/// Full 3D pose of the robot frame: origin on the floor under the axle's midpoint when the robot
/// stands upright, x forward, z up. Metres and radians (ZYX Euler angles).
struct Pose3 {
  double x = 0, y = 0, z = 0, yaw = 0, pitch = 0, roll = 0;
};

class Epuck {
 public:
  Epuck(world::World& world, const EpuckModel& model, int index, const world::Pose2& start,
        std::uint64_t seed, bool noise);
  Epuck(const Epuck&) = delete;
  Epuck& operator=(const Epuck&) = delete;
  ~Epuck();

  int index() const { return index_; }
  const EpuckModel& model() const { return model_; }

  /// RM 4.1 actuators: wheel speeds in m/s, clamped to +-command_limit.
  void set_wheels(double left, double right);
  void set_uv(UvMode mode) { uv_ = mode; }
  UvMode uv() const { return uv_; }
  double commanded_left() const { return cmd_left_; }
  double commanded_right() const { return cmd_right_; }

  /// Drives the motors for the coming control step: commanded speed with RM 4.1's
  /// multiplicative noise, limited to what the steppers can do.
  void apply_motors();
  /// Reads the sensors after the physics of a control step (with noise).
  void sense();

  /// Not safe to call from two threads at once on one robot: it keeps its last answer.
  Pose3 pose() const;
  /// Planar velocity of the robot frame origin, m/s, and yaw rate, rad/s.
  Eigen::Vector3d planar_velocity() const;
  /// Angular speed of a wheel relative to the chassis, rad/s (0 left, 1 right). The contact
  /// model's steppers turn at their driven rate (the tyre slips, not the motor).
  double wheel_rate(int wheel) const;
  /// Contact between the body and anything, in the last sub-step, is not tracked here; the
  /// world reports contacts. Body handle for tests and the swarm.
  dBodyID chassis() const { return chassis_; }

  /// RM 4.1 inputs as last sensed.
  const std::array<double, 8>& proximity() const { return proximity_; }
  const std::array<double, 3>& ground_raw() const { return ground_raw_; }
  /// RM 4.1 ground value after the majority filter: 0 black, 0.5 grey, 1 white.
  double ground() const { return ground_filtered_; }
  /// Blobs of this robot's last perceived frame (Swarm::blobs(i) perceives the current one).
  const std::vector<optics::Blob>& blobs() const { return blobs_; }
  std::vector<optics::Blob>& mutable_blobs() { return blobs_; }

  /// World position of a point given in the robot frame.
  Eigen::Vector3d to_world(const Eigen::Vector3d& p) const;
  /// World direction of a vector given in the robot frame.
  Eigen::Vector3d direction_to_world(const Eigen::Vector3d& v) const;

 private:
  world::World& world_;
  const EpuckModel& model_;
  int index_;
  bool noise_;
  core::RandomStream wheel_random_;
  core::RandomStream proximity_random_;
  core::RandomStream ground_random_;
  world::Surface body_surface_;
  std::array<world::Surface, 2> tyre_surfaces_{};
  world::Surface skid_surface_;
  world::Surface proxy_surface_;
  dBodyID chassis_ = nullptr;
  std::array<double, 8> proximity_cos_{};  // of the model's proximity_angles
  std::array<double, 8> proximity_sin_{};
  // pose()'s last answer and the body position and rotation it was computed from.
  mutable std::array<double, 15> pose_key_{};
  mutable Pose3 pose_cache_{};
  mutable bool pose_cached_ = false;
  std::array<dBodyID, 2> wheels_{};
  std::array<dJointID, 2> hinges_{};
  dGeomID body_geom_ = nullptr;
  std::array<dGeomID, 2> wheel_geoms_{};
  std::array<dGeomID, 2> skid_geoms_{};
  double cmd_left_ = 0, cmd_right_ = 0;
  /// Each wheel's ground speed at the end of the last control step (the motors' lag), m/s.
  std::array<double, 2> wheel_speed_{};
  UvMode uv_ = UvMode::kNone;
  std::array<double, 8> proximity_{};
  std::array<double, 3> ground_raw_{};
  GroundFilter ground_filter_;
  double ground_filtered_ = 1.0;
  std::vector<optics::Blob> blobs_;
};

}  // namespace habanero::epuck
