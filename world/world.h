#pragma once
// The ODE world of one simulation: bodies, the collision spaces, contact generation and the
// physics sub-step. Immutable models in, all mutable physical state owned here; several
// Worlds may live in one process and on several threads at once.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "photochromic/field.h"
#include "world/arena.h"
#include "world/ode.h"
#include "world/physics_model.h"

namespace habanero::world {

/// Contact properties of a geom (attached with dGeomSetData). The friction of a contact is the
/// smaller of its two surfaces' coefficients (Coulomb, dContactApprox1: a coefficient, not a
/// force bound), except for a driven wheel's floor contact (`drive`), see World's set_drive.
struct Surface {
  double friction = 0.0;
  /// Index of the robot the geom belongs to, -1 for the arena.
  int robot = -1;
  /// True for a robot's broad-phase proxy (its contacts are computed by the world).
  bool proxy = false;
  /// A driven wheel of the contact wheel model (epuck::WheelDrive::kContact): its floor contact
  /// drives the chassis at `drive_speed` m/s along the body's x axis projected on the
  /// floor (ODE's dContactMotion1), so the tyre pushes the body forwards at that speed within
  /// its friction.
  bool drive = false;
  double drive_speed = 0.0;
  /// The driven wheel's friction bound, newtons, along and across its rolling direction (its
  /// static load times the tyre's friction coefficient; see World's set_drive).
  double side_grip = 0.0;
  /// The driven wheel's sideways speed, m/s along the body's y axis projected on the floor
  /// (ODE's dContactMotion2): the tyre's skid in turns (epuck::EpuckModel::lateral_slip).
  double lateral_speed = 0.0;
};

class World {
 public:
  /// `floor` is the photochromic coating of the whole floor; without one the floor never
  /// colours (UV falls on it without effect).
  World(const PhysicsModel& physics, const ArenaModel& arena,
        const photochromic::PhotochromicMaterial* floor = nullptr);
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  ~World();

  const PhysicsModel& physics() const { return physics_; }
  const ArenaModel& arena() const { return arena_; }
  dWorldID ode_world() const { return world_.get(); }
  /// Space of the robots' bodies as the proximity rays see them (exact cylinders).
  dSpaceID sensor_space() const { return sensor_space_.get(); }
  /// Space of walls, blocks and obstacles (no bodies).
  dSpaceID static_space() const { return static_space_.get(); }

  /// Registers robot `robot`'s body: an upright cylinder of `radius` and `height` on `body`,
  /// centred at `offset` from the body's origin. Its contacts with walls, obstacles and other
  /// robots are computed here as upright-cylinder contacts with a speculative margin (contacts
  /// are created before the surfaces touch and let them close exactly the remaining gap in one
  /// sub-step, Catto 2013), so fast robots do not sink into walls or each other.
  void add_robot_body(int robot, dBodyID body, double radius, double height,
                      const Eigen::Vector3d& offset, const Surface* surface);

  /// Registers a geom that touches the floor (wheel, caster): it is collided directly with the
  /// floor plane, which is cheaper than going through a space (docs/sources.md §2).
  void add_floor_geom(dGeomID geom);

  /// One physics sub-step of length physics().substep.
  void substep();
  /// Simulated time, seconds.
  double time() const { return time_; }

  /// Distance along the ray from `origin` in unit direction `dir` to the first surface within
  /// `length`, ignoring geoms of robot `self`; `length` itself when nothing is hit.
  double cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double length,
                  int self) const;

  /// False when no wall, obstacle or other robot comes within `reach` of robot `robot`'s body
  /// (a cheap test that lets a robot skip casting its proximity rays).
  bool anything_within(int robot, double reach) const;

  /// The photochromic field over the arena's floor extent, or nullptr.
  photochromic::PhotochromicField* floor_field() { return floor_field_.get(); }
  const photochromic::PhotochromicField* floor_field() const { return floor_field_.get(); }
  /// Coloured fraction of the coating at p, time t (0 off the field or without coating).
  double coloured_fraction(const Eigen::Vector2d& p, double t) const;
  /// RGB reflectance of the floor at p, time t: the arena's grey level times the coating's
  /// appearance (white coating without a field).
  Eigen::Vector3d floor_rgb(const Eigen::Vector2d& p, double t) const;

  /// Numerical problems seen (non-finite state, ODE step failure); counted, never thrown.
  int warnings() const { return warnings_; }
  void warn(const std::string& what);
  const std::vector<std::string>& warning_messages() const { return warning_messages_; }

  /// Number of contact joints created in the last sub-step.
  int last_contact_count() const { return last_contacts_; }
  /// Attempts at redoing a sub-step after ODE's solver failed (World::substep: the driven
  /// wheels' box friction bound, then no floor rows for wheels and skids clear of the floor).
  /// A failure of the last attempt, or of a step without driven wheels, is a warning.
  int redone_substeps() const { return redone_substeps_; }
  /// ODE's solver reporting a problem during this world's step (called by the message
  /// handler).
  void solver_message(int num, const char* text);

 private:
  static void near_callback(void* data, dGeomID a, dGeomID b);
  // The contacts of a sub-step; without `floor_gaps`, wheels and skids clear of the floor get
  // no speculative floor contact.
  void generate_contacts(bool floor_gaps);
  // dWorldStep (or QuickStep) of one sub-step, then empties the contacts; false if the solver
  // reported a problem.
  bool step_solver();
  struct BodyState {  // of floor_bodies_[i] in saved_[i]
    std::array<dReal, 3> position{}, linear{}, angular{};
    std::array<dReal, 4> quaternion{};
  };
  std::vector<dBodyID> floor_bodies_;  // bodies of the floor geoms: every moving body
  std::vector<BodyState> saved_;
  bool has_drive_ = false;     // some floor geom is a driven wheel
  bool box_drive_ = false;     // driven wheels use the box friction bound (set_drive)
  std::vector<std::string> attempt_messages_;  // the solver's messages in this attempt
  int redone_substeps_ = 0;
  void collide_pair(dGeomID a, dGeomID b);
  void add_contact(dGeomID a, dGeomID b, const dContactGeom& geom, double friction);
  /// A contact whose signed depth may be negative (a gap): it then only limits the approach.
  // `drive`: the surface of a driven wheel on b1 (Surface::drive), or null.
  void add_speculative_contact(dBodyID b1, dBodyID b2, const Eigen::Vector3d& pos,
                               const Eigen::Vector3d& normal, double depth, double friction,
                               const Surface* drive = nullptr);
  void robot_robot(int a, int b);
  void robot_static(int robot, dGeomID other);

  struct RobotBody {
    dBodyID body = nullptr;
    double radius = 0, height = 0;
    OdeGeom proxy;  // radius + margin, in robot_space_: the broad phase
  };
  std::vector<RobotBody> robot_bodies_;
  PhysicsModel physics_;
  ArenaModel arena_;
  // ODE's default stepping "threading" is one process-wide object with fake mutexes: worlds
  // stepped on two threads at once corrupt it. Each world gets its own self-threaded one.
  // Declared before world_ so that it is destroyed after it.
  OdeThreading threading_;
  OdeWorld world_;
  OdeSpace robot_space_;   // robots' contact proxies (broad phase only)
  OdeSpace sensor_space_;  // robots' exact bodies, for rays
  OdeSpace static_space_;
  OdeJointGroup contacts_;
  OdeGeom floor_plane_;
  Surface floor_surface_;
  Surface static_surface_;
  std::vector<dGeomID> floor_geoms_;
  std::vector<dGeomID> statics_;                   // walls, blocks, obstacles
  std::vector<std::array<double, 4>> static_boxes_;  // their x/y bounding boxes (they never move)
  double time_ = 0.0;
  long substeps_ = 0;
  int warnings_ = 0;
  int last_contacts_ = 0;
  std::vector<std::string> warning_messages_;
  mutable OdeGeom ray_;
  std::unique_ptr<photochromic::PhotochromicField> floor_field_;
};

}  // namespace habanero::world
