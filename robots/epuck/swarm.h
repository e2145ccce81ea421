#pragma once
// A swarm of e-pucks in one world, advanced by the tick of docs/architecture.md: control, physics
// sub-steps, sensing. Controllers are callbacks so that this layer knows nothing of automode.
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "optics/camera_floor.h"
#include "optics/camera_render.h"
#include "optics/perception_blobs.h"
#include "optics/uv_dose.h"
#include "optics/uv_footprint.h"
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
  /// Each robot's own model (robot i the i-th; at least `robots` of them), e.g. a
  /// pseudo-reality's robot-to-robot differences; null: every robot is the Swarm's `robot`.
  /// Must outlive the Swarm. The UV footprint's self-occlusion keeps the shared model's shape.
  const std::vector<EpuckModel>* robot_models = nullptr;
};

/// The e-puck's optical devices; each may be absent.
struct SwarmOptics {
  /// The UV ring: robots with their UV module on colour the floor (needs a floor material).
  const optics::UvModuleModel* uv = nullptr;
  /// The omnidirectional turret: when enabled, a robot's camera image is rendered and perceived
  /// when its blobs are first asked for in a control step (Swarm::blobs(), Epuck::blobs()).
  const optics::CameraModel* camera = nullptr;
};

/// Reads robot's sensors and sets its actuators for the coming control step; t is the time at
/// the start of the step, seconds.
using ControlFn = std::function<void(Epuck& robot, double t)>;

/// The robot's body and wheels as the UV footprint's rays meet them (optics/uv_footprint.h).
optics::RobotOccluder footprint_occluder(const EpuckModel& robot);

class Swarm {
 public:
  /// `floor`: the photochromic coating (nullptr: the floor never colours).
  Swarm(const world::PhysicsModel& physics, const world::ArenaModel& arena, const EpuckModel& robot,
        const world::StartRegion& start, const SwarmSetup& setup,
        const photochromic::PhotochromicMaterial* floor = nullptr, const SwarmOptics& optics = {});

  world::World& world() { return *world_; }
  const world::World& world() const { return *world_; }
  std::vector<std::unique_ptr<Epuck>>& robots() { return robots_; }
  const std::vector<std::unique_ptr<Epuck>>& robots() const { return robots_; }

  /// One control step: control, physics sub-steps, sensing, checks for numerical trouble.
  void step(const ControlFn& control);
  long steps() const { return steps_; }

  /// Cameras on: blobs(i) renders and perceives robot i's image (off by default: only
  /// controllers that look need them). Requires SwarmOptics::camera.
  void set_cameras(bool on);
  bool cameras() const { return cameras_on_; }
  /// The blobs robot i's camera pipeline finds in the scene as it is now (after the last step),
  /// rendered and perceived on the first call of a step and kept for the others; empty while
  /// cameras are off. Frames nobody asks for are never rendered. Each frame's noise is drawn
  /// from a stream of its own, named by robot and step, so whether and in which order frames
  /// are perceived changes no result.
  const std::vector<optics::Blob>& blobs(int i);
  /// Camera frames rendered and perceived so far (lazy perception skips the others).
  long frames_perceived() const { return frames_perceived_; }
  /// Renders robot i's camera image now (a polar image, see optics/camera_render.h), with the
  /// frame's camera noise if noise is on: the image whose blobs blobs(i) perceives (blobs(i)
  /// renders it with OmniCamera::render_for_blobs: the same blobs, without the pixels no
  /// colour window can take).
  void render_camera(int i, cv::Mat& image) { render_camera(i, image, false); }
  /// The arena's blocks, robots and floor as the camera sees them at the current time.
  const optics::CameraModel* camera_model() const { return camera_model_; }
  /// Floor area the camera would detect as magenta now, m^2 (0 without a floor field).
  double coloured_area() const;
  /// The sub-step poses the UV footprint was swept along in the last control step (the step's
  /// start, every sub-step's end), per robot (the footprint is swept for those whose UV module
  /// was on); empty when no robot laid. With the footprint, they give the floor's doses exactly
  /// (recordings).
  const std::vector<std::vector<optics::PlanarPose>>& last_uv_paths() const {
    return laid_ ? paths_ : no_paths_;
  }
  /// Cost split of the last steps, seconds accumulated since construction.
  struct Timing {
    double physics = 0, floor = 0, camera = 0, perception = 0;
  };
  const Timing& timing() const { return timing_; }
  /// Collects the split above (a few clock reads per step); off by default.
  void set_timing(bool on) { timing_on_ = on; }
  double time() const { return static_cast<double>(steps_) * world_->physics().control_step; }

 private:
  void check_state();
  void lay_uv(double dt);
  void update_scene();
  void perceive(int i);
  void render_camera(int i, cv::Mat& image, bool for_blobs);

  std::unique_ptr<world::World> world_;
  std::vector<std::unique_ptr<Epuck>> robots_;
  long steps_ = 0;
  bool noise_ = true;
  std::uint64_t seed_ = 1;

  // UV laying.
  std::unique_ptr<optics::UvFootprint> footprint_;
  optics::UvDoseSweep sweep_;
  optics::FloorGrid grid_;
  std::vector<photochromic::CellDose> doses_;
  std::vector<std::vector<optics::PlanarPose>> paths_;  // per robot: poses at each sub-step
  bool laid_ = false;                                   // paths_ are the last step's
  std::vector<std::vector<optics::PlanarPose>> no_paths_;

  // Cameras.
  const optics::CameraModel* camera_model_ = nullptr;
  std::unique_ptr<optics::OmniCamera> camera_;
  std::unique_ptr<optics::BlobDetector> detector_;
  std::unique_ptr<optics::PhotochromicFloor> floor_view_;             // huge floors
  std::unique_ptr<optics::MirroredPhotochromicFloor> mirrored_view_;  // arenas
  std::unique_ptr<optics::FunctionFloor> plain_floor_view_;
  std::vector<optics::SceneBox> scene_boxes_;
  std::vector<optics::SceneCylinder> scene_robots_;
  std::vector<optics::SceneCylinder> others_;
  std::vector<std::uint64_t> camera_seed_;  // per robot: the seed its frames' streams derive from
  std::vector<char> perceived_;             // per robot: blobs of the current step are ready
  long frames_perceived_ = 0;
  cv::Mat image_;
  bool cameras_on_ = false;

  bool timing_on_ = false;
  Timing timing_;
};

}  // namespace habanero::epuck
