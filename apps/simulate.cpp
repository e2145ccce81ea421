#include "apps/simulate.h"

#include <charconv>
#include <chrono>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"

namespace habanero::app {

const char* const kTraceHeader = "t,robot,x,y,z,yaw,pitch,roll,v_left,v_right";

namespace {
void put(std::ostream& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.write(buf, r.ptr - buf);
}
}  // namespace

void write_trace_row(std::ostream& out, const TraceRow& r) {
  put(out, r.t);
  out << ',' << r.robot;
  for (double v : {r.pose.x, r.pose.y, r.pose.z, r.pose.yaw, r.pose.pitch, r.pose.roll,
                   r.v_left, r.v_right}) {
    out << ',';
    put(out, v);
  }
  out << '\n';
}

nlohmann::json run_simulate(const SimulateOptions& o, const TraceSink& extra_sink) {
  const auto started = std::chrono::steady_clock::now();
  const ModelSet models = load_model_set(o.sources);

  const int robots = o.robots.value_or(models.scenario.robots);
  const double duration = o.duration.value_or(models.scenario.duration);
  if (robots < 1) throw core::UsageError("--robots: must be at least 1, got " + std::to_string(robots));
  if (!(duration > 0)) throw core::UsageError("--duration: must be > 0 seconds");
  const double lim = models.robot.command_limit;
  for (double v : {o.wheel_left, o.wheel_right}) {
    if (!(std::abs(v) <= lim)) {
      throw core::UsageError("--wheels: " + std::to_string(v) +
                             " m/s is outside the commanded range [-" + std::to_string(lim) +
                             ", " + std::to_string(lim) + "] m/s of the robot model");
    }
  }

  epuck::SwarmSetup setup;
  setup.robots = robots;
  setup.seed = o.seed;
  setup.noise = o.noise;
  setup.pose0 = o.pose;
  epuck::Swarm swarm(models.physics, models.arena, models.robot, models.scenario.start, setup,
                     &models.material);

  std::unique_ptr<core::AtomicFile> trace;
  if (!o.trace_file.empty()) {
    trace = std::make_unique<core::AtomicFile>(o.trace_file);
    trace->stream() << kTraceHeader << '\n';
  }

  const long steps = std::lround(duration / models.physics.control_step);
  const auto control = [&](epuck::Epuck& r, double) { r.set_wheels(o.wheel_left, o.wheel_right); };
  for (long k = 0; k < steps; ++k) {
    if (o.stop && o.stop->load(std::memory_order_relaxed)) throw core::Interrupted();
    swarm.step(control);
    if (trace || extra_sink) {
      for (const auto& r : swarm.robots()) {
        const TraceRow row{swarm.time(), r->index(), r->pose(), r->commanded_left(),
                           r->commanded_right()};
        if (trace) write_trace_row(trace->stream(), row);
        if (extra_sink) extra_sink(row);
      }
    }
  }
  if (trace) trace->commit();

  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  nlohmann::json j;
  j["mission"] = models.scenario.name;
  j["seed"] = o.seed;
  j["score"] = 0.0;
  j["objective"] = "none";
  j["steps"] = steps;
  j["robots"] = robots;
  j["duration"] = duration;
  j["noise"] = o.noise;
  j["wall_seconds"] = wall;
  j["warnings"] = swarm.world().warnings();
  j["model_hash"] = models.hash;
  j["profile"] = "physics";
  return j;
}

}  // namespace habanero::app
