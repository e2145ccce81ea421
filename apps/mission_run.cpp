#include "apps/mission_run.h"

#include <cmath>

#include "apps/physics_plugin.h"
#include "core/error.h"
#include "core/format.h"
#include "sim/abstract_sim.h"
#include "sim/physics_sim.h"

namespace habanero::app {

namespace {

// Constant wheels and UV for --wheels runs: the foundation's test controller.
class ConstantController : public automode::Controller {
 public:
  ConstantController(const ControllerChoice& c, double control_step)
      : c_(c), control_step_(control_step) {}
  void step(const automode::Rm41Input&, automode::Rm41Output& out) override {
    out.left = c_.left;
    out.right = c_.right;
    out.uv_leds = static_cast<double>(steps_) * control_step_ < c_.uv_for ? c_.uv_leds : 0;
    ++steps_;
  }

 private:
  ControllerChoice c_;
  double control_step_;
  long steps_ = 0;
};

}  // namespace

automode::ControllerFactory controller_factory(const ControllerChoice& choice,
                                               const ModelSet& models) {
  automode::ModuleOptions modules = models.modules;
  modules.legacy_waggle = modules.legacy_waggle || choice.modules.legacy_waggle;
  const double control_step = models.physics.control_step;
  return [choice, modules, control_step](
             int, core::RandomStream random) -> std::unique_ptr<automode::Controller> {
    switch (choice.kind) {
      case ControllerChoice::Kind::kWheels:
        return std::make_unique<ConstantController>(choice, control_step);
      case ControllerChoice::Kind::kFsm:
        return std::make_unique<automode::FsmController>(choice.fsm, random, modules);
      case ControllerChoice::Kind::kNetwork:
        return std::make_unique<automode::NeuralController>(choice.network);
      case ControllerChoice::Kind::kRandomWalk:
        return std::make_unique<automode::RandomWalkController>(random, choice.random_walk_steps);
    }
    return nullptr;
  };
}

PreparedRun prepare_run(const ModelSet& models, const RunSetup& setup, bool cameras) {
  PreparedRun run;
  run.robots = setup.robots.value_or(models.scenario.robots);
  const double duration = setup.duration.value_or(models.scenario.duration);
  if (run.robots < 1) {
    throw core::UsageError("--robots: must be at least 1, got " + std::to_string(run.robots));
  }
  if (!(duration > 0) || !(duration <= kMaxDuration)) {
    throw core::UsageError("--duration " + core::format_number(duration) + ": must be in (0, " +
                           core::format_number(kMaxDuration) + "] seconds");
  }
  run.steps = std::lround(duration / models.physics.control_step);
  if (run.steps < 1) {
    throw core::UsageError("--duration " + core::format_number(duration) +
                           ": shorter than one control step (" +
                           core::format_number(models.physics.control_step) + " s)");
  }
  run.events = automode::draw_events(models.mission, models.arena, setup.seed);
  // A run that ends before the mission's scheduled event never sees it: worth a warning.
  const double end = static_cast<double>(run.steps) * models.physics.control_step;
  auto before = [&](double t, const std::string& what) {
    if (std::isfinite(t) && t < 1e299 && t > end) {
      run.warnings.push_back("the run ends at " + core::format_number(end, 6) + " s, before " +
                             what + " at " + core::format_number(t, 6) +
                             " s: the objective never sees it");
    }
  };
  if (models.mission.random_light) {
    const auto& r = *models.mission.random_light;
    before(run.events.event_time, "the mission's event (a block lights up; drawn from U[" +
                                      core::format_number(r.at_min, 6) + ", " +
                                      core::format_number(r.at_max, 6) + "] s)");
  }
  for (std::size_t g = 0; g < run.events.lights_off.size() && g < models.mission.lights.size();
       ++g) {
    const auto& l = models.mission.lights[g];
    before(run.events.lights_off[g], "light group " + std::to_string(g) +
                                         " switches off (drawn from U[" +
                                         core::format_number(l.off_min, 6) + ", " +
                                         core::format_number(l.off_max, 6) + "] s)");
  }
  const auto arena = automode::lit_arena(models.mission, run.events, models.arena);

  // Start poses, the same in both profiles: drawn from the mission's region with the run's
  // seed ("start/poses"), never on a wall or off the floor; robot 0's may be given instead.
  const double radius = models.robot.body_radius;
  const double height = models.robot.clearance + models.robot.body_height;
  std::vector<world::Pose2> poses;
  if (models.profile_kind == ProfileKind::kAbstract && models.abstract.argos_start &&
      models.scenario.start.shape != world::StartRegion::Shape::kEllipse) {
    // The profile stands for ARGoS3: its start poses for this seed (32 bits, as ARGoS takes).
    // An elliptical region (the validation scenes) has no counterpart in the original: it
    // keeps this project's draw.
    poses = world::argos_start_poses(models.scenario.start, run.robots,
                                     static_cast<std::uint32_t>(setup.seed), models.arena,
                                     *models.abstract.argos_start);
  } else {
    core::RandomStream placement(setup.seed, "start/poses");
    poses = world::place_robots(
        models.scenario.start, run.robots, placement, [&](const world::Pose2& p) {
          return world::start_pose_problem(models.arena, radius, height, p).empty();
        });
  }
  if (setup.pose) {
    const auto& p = *setup.pose;
    if (const auto problem = world::start_pose_problem(models.arena, radius, height, p);
        !problem.empty()) {
      throw core::UsageError("--pose " + core::format_number(p.x) + "," + core::format_number(p.y) +
                             "," + core::format_number(p.yaw) +
                             ": robot 0 cannot start there: " + problem);
    }
    poses[0] = p;
  }

  epuck::SwarmSetup swarm;
  swarm.robots = run.robots;
  swarm.seed = setup.seed;
  swarm.noise = setup.noise;
  swarm.poses = poses;
  if (!models.robot_models.empty()) {
    if (static_cast<int>(models.robot_models.size()) < run.robots) {
      throw core::UsageError("the models folder has per-robot models (robots/epuck-NNN.xml) for " +
                             std::to_string(models.robot_models.size()) + " robots; this run has " +
                             std::to_string(run.robots) +
                             " (write the realities with `realities --robots " +
                             std::to_string(run.robots) + "`)");
    }
    swarm.robot_models = &models.robot_models;
  }
  if (models.profile_kind == ProfileKind::kPhysics) {
    automode::PhysicsSetup ps;
    ps.physics = &models.physics;
    ps.robot = &models.robot;
    ps.floor = &models.material;
    ps.uv = &models.uv;
    ps.camera = &models.camera;
    ps.cameras = cameras || setup.cameras;
    // The physics plug-in (apps/physics_plugin.h) makes it: loaded on the first physics run.
    run.sim = physics_plugin().make_simulation(ps, arena, models.scenario.start, swarm);
  } else {
    run.sim = std::make_unique<automode::AbstractSimulation>(
        models.abstract, models.robot, arena, models.scenario.start, run.robots, setup.seed,
        setup.noise, poses, models.robot_models.empty() ? nullptr : &models.robot_models);
  }
  run.profile = profile_name(models.profile_kind);
  return run;
}

}  // namespace habanero::app
