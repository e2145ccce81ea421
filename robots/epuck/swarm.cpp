#include "robots/epuck/swarm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/error.h"

namespace habanero::epuck {

Swarm::Swarm(const world::PhysicsModel& physics, const world::ArenaModel& arena,
             const EpuckModel& robot, const world::StartRegion& start, const SwarmSetup& setup,
             const photochromic::PhotochromicMaterial* floor, const SwarmOptics& optics)
    : world_(std::make_unique<world::World>(physics, arena, floor)),
      noise_(setup.noise),
      seed_(setup.seed),
      camera_model_(optics.camera) {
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
  if (setup.robot_models && setup.robot_models->size() < poses.size()) {
    throw core::UsageError("per-robot models for " + std::to_string(setup.robot_models->size()) +
                           " robots, the run has " + std::to_string(poses.size()));
  }
  robots_.reserve(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const EpuckModel& own = setup.robot_models ? (*setup.robot_models)[i] : robot;
    if (physics.contact_margin < 2 * own.max_speed * physics.substep) {
      throw core::ModelError("robot " + std::to_string(i) + ": physics contact margin " +
                             std::to_string(physics.contact_margin) +
                             " m is below 2 x max_speed x substep: raise physics.contact.margin");
    }
    robots_.push_back(std::make_unique<Epuck>(*world_, own, static_cast<int>(i), poses[i],
                                              setup.seed, setup.noise));
  }
  for (auto& r : robots_) r->sense();

  if (optics.uv && world_->floor_field()) {
    footprint_ = std::make_unique<optics::UvFootprint>(*optics.uv, footprint_occluder(robot),
                                                       physics.floor_cell_size);
    grid_ = optics::FloorGrid::of(*world_->floor_field());
  }
  if (camera_model_) {
    // OpenCV's own thread pool (TBB here) spins up workers for every small colour conversion of
    // a camera frame: measured 25 % of a run's time in thread hand-offs. Simulations run in
    // parallel with each other instead, so OpenCV stays sequential (process-wide, idempotent).
    cv::setNumThreads(0);
    camera_ = std::make_unique<optics::OmniCamera>(*camera_model_);
    detector_ = std::make_unique<optics::BlobDetector>(*camera_model_);
    const auto& arena_model = world_->arena();
    auto grey = [&arena_model](const Eigen::Vector2d& p) { return arena_model.reflectance_at(p); };
    if (const auto* field = world_->floor_field()) {
      // A dense mirror makes a camera's floor read a load and two multiplies instead of a hash
      // look-up and two exponentials (optics/camera_floor.h); it costs 8 bytes a cell, so the
      // 20 x 20 m validation floor reads the field directly.
      if (static_cast<long>(field->columns()) * field->rows() <= 8'000'000L) {
        mirrored_view_ = std::make_unique<optics::MirroredPhotochromicFloor>(*field, grey, 0.0);
      } else {
        floor_view_ = std::make_unique<optics::PhotochromicFloor>(*field, grey);
      }
    } else {
      plain_floor_view_ = std::make_unique<optics::FunctionFloor>([grey](const Eigen::Vector2d& p) {
        const auto g = static_cast<float>(grey(p));
        return optics::Rgb{g, g, g};
      });
    }
    for (const auto& b : arena_model.boxes) {
      optics::SceneBox sb;
      sb.x = b.x;
      sb.y = b.y;
      sb.z = b.z;
      sb.yaw = b.yaw;
      sb.size_x = b.size_x;
      sb.size_y = b.size_y;
      sb.size_z = b.size_z;
      sb.led_height = b.led_height;
      scene_boxes_.push_back(sb);
    }
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      camera_seed_.push_back(
          core::RandomStream(setup.seed, "robot/" + std::to_string(i) + "/camera").next_u64());
    }
    perceived_.assign(robots_.size(), 0);
    update_scene();
  }
}

void Swarm::set_cameras(bool on) {
  if (on && !camera_) throw core::UsageError("cameras requested but no camera model was given");
  cameras_on_ = on;
  std::fill(perceived_.begin(), perceived_.end(), 0);
  if (!on) {
    for (auto& r : robots_) r->mutable_blobs().clear();
  }
}

namespace {

// The robot's module and the optics name the same trail (core::UvTrail).
optics::UvMode optics_mode(UvMode m) { return m; }

std::optional<optics::BlobColour> blob_colour(world::LedColour c) {
  switch (c) {
    case world::LedColour::kRed:
      return optics::BlobColour::kRed;
    case world::LedColour::kGreen:
      return optics::BlobColour::kGreen;
    case world::LedColour::kBlue:
      return optics::BlobColour::kBlue;
    case world::LedColour::kCyan:
      return optics::BlobColour::kCyan;
    case world::LedColour::kYellow:
      return optics::BlobColour::kYellow;
    case world::LedColour::kMagenta:
      return optics::BlobColour::kMagenta;
    case world::LedColour::kOff:
    case world::LedColour::kWhite:
      return std::nullopt;
  }
  return std::nullopt;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

optics::RobotOccluder footprint_occluder(const EpuckModel& robot) {
  optics::RobotOccluder occluder;
  occluder.body_radius = robot.body_radius;
  occluder.body_bottom = robot.clearance;
  occluder.body_top = robot.clearance + robot.body_height;
  occluder.wheel_radius = robot.wheel_radius;
  occluder.wheel_separation = robot.wheel_separation;
  occluder.wheel_width = 0.0;  // discs in their mid-planes: the O-ring tyres are thin
  return occluder;
}

void Swarm::lay_uv(double dt) {
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const auto& r = *robots_[i];
    if (r.uv() == UvMode::kNone) continue;
    const Pose3 p = r.pose();
    const auto kernel = footprint_->kernel(optics_mode(r.uv()), p.pitch, p.roll);
    sweep_.sweep_path(*kernel, paths_[i], dt, grid_, doses_);
  }
}

void Swarm::update_scene() {
  const double t = world_->time();
  const auto& boxes = world_->arena().boxes;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const auto c = boxes[k].has_leds ? blob_colour(boxes[k].colour_at(t)) : std::nullopt;
    scene_boxes_[k].has_leds = c.has_value();
    if (c) scene_boxes_[k].led = optics::led_emission(*c);
  }
  scene_robots_.resize(robots_.size());
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const auto& m = robots_[i]->model();
    const Pose3 p = robots_[i]->pose();
    auto& c = scene_robots_[i];
    c.x = p.x;
    c.y = p.y;
    c.radius = m.body_radius;
    c.bottom = m.clearance;
    c.top = m.clearance + m.body_height;
  }
  if (floor_view_) floor_view_->set_time(t);
  if (mirrored_view_) mirrored_view_->set_time(t);
}

void Swarm::render_camera(int i, cv::Mat& image, bool for_blobs) {
  if (!camera_) throw core::UsageError("no camera model");
  others_.clear();
  for (std::size_t k = 0; k < scene_robots_.size(); ++k) {
    if (static_cast<int>(k) != i) others_.push_back(scene_robots_[k]);
  }
  optics::CameraScene scene;
  scene.boxes = scene_boxes_;
  scene.cylinders = others_;
  scene.floor = mirrored_view_ ? static_cast<const optics::FloorAppearance*>(mirrored_view_.get())
                : floor_view_  ? static_cast<const optics::FloorAppearance*>(floor_view_.get())
                               : plain_floor_view_.get();
  const Pose3 p = robots_[static_cast<std::size_t>(i)]->pose();
  const optics::ViewerPose viewer{p.x, p.y, p.yaw};
  if (noise_) {
    // The frame's own stream: robot i's camera seed mixed with the step count.
    core::RandomStream noise(
        core::splitmix64(camera_seed_[static_cast<std::size_t>(i)] ^
                         core::splitmix64(static_cast<std::uint64_t>(steps_))));
    if (for_blobs) {
      camera_->render_for_blobs(scene, viewer, image, noise);
    } else {
      camera_->render(scene, viewer, image, noise);
    }
  } else if (for_blobs) {
    camera_->render_for_blobs(scene, viewer, image);
  } else {
    camera_->render(scene, viewer, image);
  }
}

const std::vector<optics::Blob>& Swarm::blobs(int i) {
  const auto k = static_cast<std::size_t>(i);
  if (k >= robots_.size()) {
    throw core::UsageError("robot " + std::to_string(i) + ": the swarm has " +
                           std::to_string(robots_.size()) + " robots");
  }
  if (cameras_on_ && !perceived_[k]) {
    perceive(i);
    perceived_[k] = 1;
    ++frames_perceived_;
  }
  return robots_[k]->blobs();
}

void Swarm::perceive(int i) {
  const auto t0 = Clock::now();
  render_camera(i, image_, true);
  const auto t1 = Clock::now();
  detector_->detect(image_, robots_[static_cast<std::size_t>(i)]->mutable_blobs());
  if (timing_on_) {
    timing_.camera += std::chrono::duration<double>(t1 - t0).count();
    timing_.perception += seconds_since(t1);
  }
}

double Swarm::coloured_area() const {
  const auto* field = world_->floor_field();
  if (!field) return 0.0;
  const double t = world_->time();
  std::size_t n = 0;
  field->for_each_touched([&](photochromic::CellIndex c) {
    if (photochromic::detectable(field->material(), field->coloured_fraction(c, t))) ++n;
  });
  return static_cast<double>(n) * field->cell_size() * field->cell_size();
}

void Swarm::step(const ControlFn& control) {
  const double t = time();
  for (auto& r : robots_) {
    control(*r, t);
    r->apply_motors();
  }
  const int n = world_->physics().substeps_per_control_step();
  bool laying = false;
  if (footprint_) {
    for (auto& r : robots_) laying = laying || r->uv() != UvMode::kNone;
  }
  double floor_seconds = 0;
  const auto started = Clock::now();
  const double step_begin = world_->time();
  auto record = [&](bool first) {
    paths_.resize(robots_.size());
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      if (first) paths_[i].clear();
      const Pose3 p = robots_[i]->pose();
      paths_[i].push_back({p.x, p.y, p.yaw});
    }
  };
  laid_ = laying;
  if (laying) record(true);
  for (int k = 0; k < n; ++k) {
    world_->substep();
    if (laying) record(false);
  }
  if (laying) {
    // The footprint is swept along the path through every sub-step's pose (a continuous trail
    // whatever the speed), and the floor takes the control step's doses at once, as constant
    // irradiance over the 100 ms. Photo-colouring depends on the dose alone (dx/dt =
    // k_uv(t) (1 - x) integrates to 1 - (1 - x0) exp(-sigma dose)), so the only approximation is
    // in the thermal fading during the step, k_th dt <= 0.02 for the shipped floor: second
    // order, for one floor update per control step whatever the sub-step (measured with five
    // 20 ms sub-steps: updating per sub-step made the floor 60 % of a laying swarm's time).
    const auto f0 = Clock::now();
    doses_.clear();
    lay_uv((world_->time() - step_begin) / n);
    if (!doses_.empty()) {
      world_->floor_field()->expose(doses_, step_begin, world_->time());
      if (mirrored_view_) mirrored_view_->refresh_last_batch(world_->time());
    }
    if (timing_on_) floor_seconds += seconds_since(f0);
  }
  if (auto* field = world_->floor_field()) {
    // Every control step, laying or not (replay does the same: apps/replay.cpp); the field
    // itself spaces its passes by the model's release interval.
    const auto released = field->release_faded(world_->time());
    if (!released.empty() && mirrored_view_) mirrored_view_->forget(released);
  }
  ++steps_;
  check_state();
  for (auto& r : robots_) r->sense();
  if (timing_on_) {
    timing_.floor += floor_seconds;
    timing_.physics += seconds_since(started) - floor_seconds;
  }
  std::fill(perceived_.begin(), perceived_.end(), 0);  // the scene changed: new frames
  // The scene every frame of this step sees, built once. The floor views' time (the mirror's
  // epoch, rebase_if_far) thus moves at every step, not only on steps where a frame is
  // rendered, so its rounding is the same whichever frames are perceived.
  if (camera_) update_scene();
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
