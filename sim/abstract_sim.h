#pragma once
// The `abstract` fidelity profile: the ORIGINAL ARGoS abstraction of the Habanero experiments
// (docs/original.md §1, §6; docs/sources.md §5), kept so that reality-gap studies can compare it
// with the physics-accurate profile on the same controllers and missions.
//
// What it models, per 100 ms control step, and nothing more:
//  - kinematic 2D differential drive with RM 4.1's multiplicative wheel noise, integrated
//    exactly (unicycle arc), no dynamics, no slip;
//  - robots as circles, obstacles as oriented rectangles and circles, overlaps resolved by
//    pushing bodies apart (position-based, a few Gauss-Seidel sweeps);
//  - proximity as 2D rays through the RM 4.1 quadratic curve, ground through RM 4.1's majority
//    filter over the arena's patches;
//  - the pheromone as the original's binary grid of virtual floor LEDs (3 cm pitch, 400-step
//    timer, stamped around the robot centre), which ground sensors do not see;
//  - the camera as an oracle returning every magenta cell and every lit LED in range (an LED
//    only when no other robot or obstacle cuts the line of sight), exact bearing and
//    distance, no pixels, no noise.
// All constants live in models/profiles/abstract.xml (AbstractProfile) and models/epuck.xml
// (EpuckModel: sensor angles, curve, ground positions and filter, noise levels). The robot
// model's calibrated motors (speed factor, lag, lateral slip) are not simulated here: the
// original ARGoS e-puck has no equivalent (docs/physics.md, "Motors").
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "automode/modules.h"
#include "core/model.h"
#include "core/random.h"
#include "robots/epuck/epuck_model.h"
#include "robots/epuck/rm41.h"
#include "sim/pheromone_grid.h"
#include "sim/simulation.h"
#include "world/arena.h"
#include "world/argos_start.h"
#include "world/scenario.h"

namespace habanero::automode {

/// Constants of the ARGoS abstraction (models/profiles/abstract.xml; sources there).
struct AbstractProfile {
  // Robot geometry (ARGoS e-puck, docs/original.md §1).
  double body_radius = 0.035;       ///< m
  double wheel_separation = 0.053;  ///< m between the wheels
  double body_height = 0.076;       ///< m (camera occlusion)

  /// Proximity rays: from proximity_ring_radius (m from the centre) outward, along the angles
  /// RM 4.1 reports (epuck.xml) unless proximity_ring_start is set: then along 8 evenly spaced
  /// directions start + k pi/4 (ARGoS's e-puck sensor ring), while the controller is still told
  /// RM 4.1's angles.
  double proximity_ring_radius = 0.035;
  std::optional<double> proximity_ring_start;

  /// Control step, s (RM 4.1: 10 steps per second). Pheromone timers count these steps.
  double control_step = 0.1;

  // Collisions.
  int collision_iterations = 16;     ///< at most this many Gauss-Seidel sweeps per step
  double contact_margin = 0.035;     ///< broad-phase margin beyond touching, m
  double overlap_tolerance = 0.001;  ///< residual overlap counted as a warning, m
  /// Robot-robot overlaps: false shares each correction equally (robots push each other at
  /// half speed); true ("blocked") gives each robot of a pair a share in proportion to how far
  /// it moved toward the other this step, so that a robot driving into a standing one is
  /// stopped instead of shoving it (equal shares when neither moved toward the other). The
  /// original's e-pucks are driven by velocity constraints of equal maximum force, so one
  /// cannot push another that holds its place. (The second half of the sweeps shares equally,
  /// so that a wedged pile still comes apart.)
  bool blocked_pushing = false;
  /// Coulomb friction coefficient of robots against boxes and cylinders (0: they slide along
  /// them freely): a robot held out of an obstacle loses as much of its step's motion along
  /// the surface as friction x the push (<collisions wall_friction>).
  double wall_friction = 0.0;

  // Pheromone grid (docs/original.md §6).
  double pheromone_pitch = 0.03;      ///< cell side, m
  int pheromone_timer = 400;          ///< steps a stamped cell stays magenta
  /// The first control step (from 1) whose laying stamps the grid: the original stamps from
  /// its second (its loop functions clear the robots' UV state on the first, "to solve reset
  /// bug").
  long pheromone_stamp_from_step = 1;
  double thin_stamp_radius = 0.02;    ///< m around the robot centre, 3 UV LEDs
  double thick_stamp_radius = 0.045;  ///< m around the robot centre, 9 UV LEDs

  // Omnidirectional camera oracle.
  double camera_range = 0.335;   ///< horizontal distance from the robot centre, m
  double camera_height = 0.122;  ///< m above the floor (occlusion by heights)
  /// Occlusion as ARGoS's dynamics2d tests it: the line from the camera (camera_height above
  /// the robot centre) to the target (an LED at its height, a floor cell at 0) is blocked by a
  /// body when, where it enters the body's outline, its height lies within the body's (robots
  /// body_height, boxes and cylinders their own); floor cells can be hidden too. false: the
  /// plane test (an LED is hidden by any body across the 2D segment, floor cells never).
  bool height_occlusion = false;

  /// LEDs of a lit block, as positions along the block's long side in units of its length
  /// (0 = middle, +-0.5 = ends), on the face toward the centre of the floor.
  std::vector<double> led_positions = {-0.25, 0.25};

  /// The control software's module semantics in this profile (<modules>): the original's.
  ModuleOptions modules;

  /// <dynamics>: the body's forward speed and turn rate reach the commanded ones at these
  /// constant rates (m/s^2, rad/s^2), as the original's dynamics2d e-puck (velocity constraints
  /// of bounded force and torque) does; unset: at once.
  std::optional<double> linear_acceleration;
  std::optional<double> angular_acceleration;

  /// <start stream="argos">: robots start where ARGoS3 starts them for the run's seed
  /// (world/argos_start.h; the seed taken modulo 2^32), instead of this project's draw, in the
  /// missions whose start region is the original's (a ring or a rectangle; an ellipse keeps
  /// this project's draw).
  std::optional<world::ArgosStartSetup> argos_start;
};

/// Reads a <profile kind="abstract"> document; throws core::ModelError listing every problem
/// with file and line.
AbstractProfile load_abstract_profile(const core::ModelDocument& document);

class AbstractSimulation : public SwarmSimulation {
 public:
  /// `arena` is the lit arena (mission schedule written into its blocks); it is copied. Start
  /// poses are drawn from `start` with the stream "start/poses" unless `poses` is given (its
  /// size must equal `robots`). `robot_models`, if given, is each robot's own model (robot i
  /// the i-th; at least `robots` of them): its sensors, noise and ground filter; `robot` is
  /// every robot's otherwise. Throws core::UsageError on inconsistent arguments.
  AbstractSimulation(const AbstractProfile& profile, const epuck::EpuckModel& robot,
                     const world::ArenaModel& arena, const world::StartRegion& start, int robots,
                     std::uint64_t seed, bool noise,
                     std::optional<std::vector<world::Pose2>> poses = std::nullopt,
                     const std::vector<epuck::EpuckModel>* robot_models = nullptr);

  int robots() const override { return static_cast<int>(robots_.size()); }
  void read(int i, Rm41Input& in, bool blobs = true) override;
  void write(int i, const Rm41Output& out) override;
  void step() override;
  double time() const override { return static_cast<double>(steps_) * profile_.control_step; }
  RobotView view(int i) const override;
  const world::ArenaModel& arena() const override { return arena_; }
  Eigen::Vector3d floor_rgb(const Eigen::Vector2d& p) const override;
  double floor_coloured_area() const override;
  int warnings() const override { return warnings_; }

  /// Planar pose of robot i (centre, yaw in (-pi, pi]).
  world::Pose2 pose(int i) const;
  /// Control steps done.
  long steps() const { return steps_; }
  /// Whether the pheromone cell containing p is magenta now (false off the grid).
  bool magenta_at(const Eigen::Vector2d& p) const;

 private:
  struct Robot {
    Robot(std::uint64_t seed, int index, int ground_window);
    std::size_t model = 0;                               // index into models_
    Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m
    double yaw = 0.0;                                    // rad
    double left = 0.0, right = 0.0;                      // commanded wheel speeds, m/s
    double speed = 0.0, turn_rate = 0.0;                 // the body's, with <dynamics> (m/s, rad/s)
    Eigen::Vector2d moved = Eigen::Vector2d::Zero();     // this step's own motion, m
    Eigen::Vector2d start = Eigen::Vector2d::Zero();     // the step's starting position, m
    Eigen::Vector2d free = Eigen::Vector2d::Zero();      // where its own motion took it, m
    int uv_leds = 0;
    core::RandomStream wheel_random;
    core::RandomStream proximity_random;
    core::RandomStream ground_random;
    std::array<double, 8> proximity{};
    epuck::GroundFilter ground_filter;
    double ground = 1.0;
    std::vector<Rm41Blob> blobs;    // reused every step: no allocation once warm
    std::vector<Rm41Blob> magenta;  // every magenta blob, when made this step
  };
  /// A box as the 2D geometry needs it.
  struct Box {
    Eigen::Vector2d centre;
    Eigen::Vector2d axis_x, axis_y;  // unit axes of the box frame in the world
    double half_x, half_y;           // m
    double bound;                    // radius of the circumscribed circle, m
  };
  struct Led {
    Eigen::Vector2d position;  // m, on the block's face
    int box;                   // index into arena_.boxes / boxes_
  };

  /// Throws core::UsageError unless 0 <= i < robots().
  void check_index(int i) const;
  Robot& robot_at(int i);
  const Robot& robot_at(int i) const;
  void move(Robot& r);
  void resolve_collisions();
  /// Moves a robot centre p out of box b / cylinder c; returns the overlap removed, m.
  double push_out_of_box(Eigen::Vector2d& p, const Box& b) const;
  double push_out_of_cylinder(Eigen::Vector2d& p, const world::CylinderSpec& c) const;
  /// Signed distance from p to the outline of b (negative inside), m.
  static double box_gap(const Eigen::Vector2d& p, const Box& b);
  void stamp_pheromone();
  /// Colours of the block LEDs at time().
  void update_leds();
  void sense(int i);
  void sense_proximity(int i);
  void sense_ground(Robot& r);
  void sense_blobs(int i);
  /// Robot i's magenta blobs after every earlier one of `out`: all of them (query nullptr), or
  /// at least those `query` needs (Rm41Input::QuerySource), skipping the cells outside its
  /// window before their occlusion test and, with query->first, stopping at the first in it.
  void scan_magenta(int i, const Rm41Input::BlobQuery* query, std::vector<Rm41Blob>& out);
  /// The blobs of robot i's lit LEDs, of `colour` only when given, appended to `out`.
  void scan_leds(int i, const BlobColour* colour, std::vector<Rm41Blob>& out);
  /// The sources read() gives a controller (Rm41Input::BlobSource and QuerySource).
  static void fetch_blobs(void* self, int robot, double read_time, std::vector<Rm41Blob>& out);
  static void fetch_query(void* self, int robot, double read_time,
                          const Rm41Input::BlobQuery& query, std::vector<Rm41Blob>& out);
  void check_read_time(double read_time) const;
  /// Distance along the ray o + t u (|u| = 1), t in [0, max], to the first of the obstacles
  /// gathered in near_robots_ / near_boxes_ / near_cylinders_; `max` when nothing is hit.
  double cast_ray(const Eigen::Vector2d& o, const Eigen::Vector2d& u, double max) const;
  /// Fills sight_robots_ / sight_boxes_ / sight_cylinders_ for robot i's camera.
  void gather_sight_obstacles(int i);
  /// Whether the camera of the robot last passed to gather_sight_obstacles (at a) is kept from
  /// seeing the point b at height z_b (within the camera range) by another robot, a cylinder
  /// or a box other than `own_box` (-1: none), among those gather_sight_obstacles listed:
  /// with height_occlusion, ARGoS's test at the point where the line enters each body; without,
  /// any body the 2D segment a-b crosses.
  /// `statics` false: only the robots are tested (the caller knows no box or cylinder can
  /// cut the segment).
  bool line_of_sight_blocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double z_b,
                             int own_box, bool statics = true) const;
  /// Grid index of the cell containing p, -1 off the grid.

  AbstractProfile profile_;
  // Every robot's model (one, shared) or each robot's own (Robot::model indexes it).
  std::vector<epuck::EpuckModel> models_;
  const epuck::EpuckModel& model_of(const Robot& r) const { return models_[r.model]; }
  world::ArenaModel arena_;
  bool noise_;
  std::vector<Robot> robots_;
  std::vector<Box> boxes_;
  std::vector<Led> leds_;
  std::vector<BlobColour> led_colour_;  // per LED this step (valid where led_lit_)
  std::vector<char> led_lit_;
  // Contacts the collision sweeps visit this step: robot pairs, and (robot, obstacle) with
  // obstacle = box index or boxes + cylinder index (scratch, reused).
  std::vector<std::pair<int, int>> contact_pairs_, contact_statics_;
  // Obstacles within reach of the robot being sensed (scratch, reused).
  std::vector<int> near_robots_, near_boxes_, near_cylinders_;
  // Bodies that can stand in the camera's lines of sight of the robot being sensed: those
  // reaching into its camera range (scratch, reused; line_of_sight_blocked reads them).
  std::vector<int> sight_robots_, sight_boxes_, sight_cylinders_;

  // Pheromone grid: cell (ix, iy) has centre (x0 + (ix + 1/2) pitch, y0 + (iy + 1/2) pitch).
  // A cell is magenta while steps_ < expiry, which equals the original's per-tick countdown
  // of a 400-tick timer without touching every cell every step.
  PheromoneGrid grid_;
  std::vector<char> blobs_stale_;    // per robot: blobs not made since the last sense
  std::vector<char> magenta_stale_;  // per robot: Robot::magenta not made since then

  long steps_ = 0;
  int warnings_ = 0;
};

}  // namespace habanero::automode
