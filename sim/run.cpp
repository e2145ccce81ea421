#include "sim/run.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.h"
#include "core/format.h"

namespace habanero::automode {

const std::vector<std::vector<core::Pose2>>& SwarmSimulation::last_uv_paths() const {
  static const std::vector<std::vector<core::Pose2>> kNone;
  return kNone;
}

namespace {

// Watches every robot after every control step; see RunResult::health.
class HealthWatch {
 public:
  HealthWatch(const SwarmSimulation& sim, HealthLimits limits)
      : limits_(limits), reported_(static_cast<std::size_t>(sim.robots()), 0u) {
    for (int i = 0; i < sim.robots(); ++i) last_.push_back(sim.view(i).position);
    last_time_ = sim.time();
  }

  void observe(const SwarmSimulation& sim, std::vector<std::string>& out) {
    const double t = sim.time();
    const double dt = t - last_time_;
    const auto& a = sim.arena();
    for (int i = 0; i < sim.robots(); ++i) {
      const RobotView v = sim.view(i);
      const auto k = static_cast<std::size_t>(i);
      const Eigen::Vector2d p = v.position;
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(v.z) ||
          !std::isfinite(v.yaw) || !std::isfinite(v.pitch) || !std::isfinite(v.roll)) {
        report(t, i, kNotANumber, "its pose is not a number", out);
        continue;  // nothing else can be judged
      }
      if (v.z < -limits_.below_floor) {
        report(t, i, kBelowFloor, "below the floor (z = " + mm(v.z) + ")", out);
      }
      if (std::abs(v.pitch) > limits_.tilt || std::abs(v.roll) > limits_.tilt) {
        report(t, i, kTipped, "tipped over (pitch " + deg(v.pitch) + ", roll " + deg(v.roll) + ")",
               out);
      }
      if (p.x() < a.floor_x_min - limits_.off_floor || p.x() > a.floor_x_max + limits_.off_floor ||
          p.y() < a.floor_y_min - limits_.off_floor || p.y() > a.floor_y_max + limits_.off_floor) {
        report(t, i, kOffFloor,
               "off the arena's floor at (" + core::format_number(p.x(), 6) + ", " +
                   core::format_number(p.y(), 6) + ") m",
               out);
      }
      const double moved = (p - last_[k]).norm();
      if (dt > 0 && moved > limits_.speed * dt + limits_.jump_slack) {
        report(t, i, kJump,
               "moved " + core::format_number(moved, 4) + " m in one " +
                   core::format_number(dt, 4) + " s step (more than " +
                   core::format_number(limits_.speed, 3) + " m/s: not physically possible)",
               out);
      }
      last_[k] = p;
    }
    last_time_ = t;
  }

 private:
  enum Kind : unsigned { kNotANumber = 1, kBelowFloor = 2, kTipped = 4, kOffFloor = 8, kJump = 16 };
  static std::string mm(double z) { return core::format_number(z * 1000, 4) + " mm"; }
  static std::string deg(double a) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f deg", a * 180 / std::numbers::pi);
    return b;
  }
  void report(double t, int robot, Kind kind, const std::string& what,
              std::vector<std::string>& out) {
    auto& seen = reported_[static_cast<std::size_t>(robot)];
    if (seen & kind) return;
    seen |= kind;
    char when[48];
    std::snprintf(when, sizeof when, "t = %.1f s: robot %d: ", t, robot);
    out.push_back(when + what);
  }
  HealthLimits limits_;
  std::vector<unsigned> reported_;
  std::vector<Eigen::Vector2d> last_;
  double last_time_ = 0.0;
};

}  // namespace

RunResult run_mission(SwarmSimulation& sim, const ObjectiveModel& objective_model,
                      const MissionEvents& events, const ControllerFactory& make,
                      std::uint64_t seed, long steps, const StepObserver& observer,
                      const std::atomic<bool>* stop) {
  const int n = sim.robots();
  std::vector<std::unique_ptr<Controller>> controllers;
  for (int i = 0; i < n; ++i) {
    controllers.push_back(
        make(i, core::RandomStream(seed, "robot/" + std::to_string(i) + "/controller")));
  }
  Objective objective(objective_model, events);
  std::vector<Eigen::Vector2d> positions(static_cast<std::size_t>(n));
  auto collect = [&] {
    for (int i = 0; i < n; ++i) positions[static_cast<std::size_t>(i)] = sim.view(i).position;
  };
  collect();
  objective.start(positions);
  HealthWatch health(sim, HealthLimits{});
  std::vector<std::string> health_warnings;
  Rm41Input in;
  Rm41Output out;
  std::vector<int> states(static_cast<std::size_t>(n), 0);
  for (long k = 0; k < steps; ++k) {
    if (stop && stop->load(std::memory_order_relaxed)) throw core::Interrupted();
    for (int i = 0; i < n; ++i) {
      auto& controller = *controllers[static_cast<std::size_t>(i)];
      sim.read(i, in, controller.reads_blobs());
      out = {};
      controller.step(in, out);
      sim.write(i, out);
      states[static_cast<std::size_t>(i)] = controller.state();
    }
    sim.step();
    collect();
    objective.observe(sim.time(), positions);
    health.observe(sim, health_warnings);
    if (observer) observer(sim, states, objective.score());
  }
  RunResult r;
  r.score = objective.score();
  r.cost = objective.cost();
  r.steps = steps;
  r.warnings = sim.warnings() + static_cast<int>(health_warnings.size());
  r.health = std::move(health_warnings);
  r.floor_coloured_area = sim.floor_coloured_area();
  return r;
}

}  // namespace habanero::automode
