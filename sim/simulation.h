#pragma once
// One simulated run of a swarm in a fidelity profile, as the control software and the mission
// see it: RM 4.1 in and out per robot, a control step at a time. The physics profile (ODE
// e-pucks, photochromic floor, rendered camera) and the abstract profile (the original ARGoS
// abstraction) both implement it, so the same controllers and objectives run in either.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "robots/epuck/rm41.h"
#include "world/arena.h"

namespace habanero::automode {

/// What a top-down view needs to draw one robot.
struct RobotView {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< m
  double yaw = 0.0;                                    ///< rad
  double radius = 0.035;                               ///< m
  int uv_leds = 0;                                     ///< 0, 3, 9
  double z = 0.0, pitch = 0.0, roll = 0.0;             ///< m, rad (0 in 2D profiles)
  double v_left = 0.0, v_right = 0.0;                  ///< commanded wheel speeds, m/s
};

class SwarmSimulation {
 public:
  virtual ~SwarmSimulation() = default;
  virtual int robots() const = 0;
  /// RM 4.1 inputs of robot i as sensed at the end of the last control step. With `blobs`
  /// false, Rm41Input::blobs is left empty and the camera need not be simulated for this robot
  /// and step (Controller::reads_blobs); what the robot would have seen is the same either way.
  virtual void read(int i, Rm41Input& in, bool blobs = true) = 0;
  /// RM 4.1 outputs of robot i for the coming control step.
  virtual void write(int i, const Rm41Output& out) = 0;
  /// One 100 ms control step of the whole swarm (actuation, physics, floor, sensing).
  virtual void step() = 0;
  /// Simulated time, s.
  virtual double time() const = 0;
  virtual RobotView view(int i) const = 0;
  /// The arena, with this run's LED schedule.
  virtual const world::ArenaModel& arena() const = 0;
  /// Floor colour seen from above at p (RGB in [0, 1]), for pictures.
  virtual Eigen::Vector3d floor_rgb(const Eigen::Vector2d& p) const = 0;
  /// Area of floor the camera would detect as magenta now, m^2.
  virtual double floor_coloured_area() const = 0;
  /// Numerical problems seen so far.
  virtual int warnings() const = 0;

  // What only the physics profile has (nothing, or 0, in the abstract one). They are here so
  // that code outside the physics plug-in (apps/physics_plugin.h) never names its types.
  /// The sub-step poses the UV footprint was swept along in the last control step, per robot
  /// (empty when nobody laid).
  virtual const std::vector<std::vector<core::Pose2>>& last_uv_paths() const;
  /// The world's messages of numerical trouble so far (ODE's solver), with their times.
  virtual std::vector<std::string> world_messages() const { return {}; }
  /// Sub-steps the solver failed and the world redid.
  virtual int redone_substeps() const { return 0; }
  /// The photochromic field's cells stored now and released after fading to white so far.
  virtual std::size_t floor_cells_stored() const { return 0; }
  virtual std::size_t floor_cells_released() const { return 0; }
};

}  // namespace habanero::automode
