#include "apps/simulate.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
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

std::vector<unsigned char> floor_png(const world::World& world, double t) {
  const auto* field = world.floor_field();
  if (!field) throw core::UsageError("--floor-out: the run has no photochromic floor");
  int c0 = 0, r0 = 0, c1 = field->columns() - 1, r1 = field->rows() - 1;
  if (static_cast<long>(field->columns()) * field->rows() > 16'000'000L) {
    c0 = field->columns();
    r0 = field->rows();
    c1 = r1 = -1;
    field->for_each_touched([&](photochromic::CellIndex c) {
      c0 = std::min(c0, c.ix);
      c1 = std::max(c1, c.ix);
      r0 = std::min(r0, c.iy);
      r1 = std::max(r1, c.iy);
    });
    if (c1 < 0) c0 = r0 = c1 = r1 = 0;  // nothing lit: one white pixel
    c0 = std::max(0, c0 - 8);
    r0 = std::max(0, r0 - 8);
    c1 = std::min(field->columns() - 1, c1 + 8);
    r1 = std::min(field->rows() - 1, r1 + 8);
  }
  cv::Mat image(r1 - r0 + 1, c1 - c0 + 1, CV_16UC1, cv::Scalar(0));
  field->for_each_touched([&](photochromic::CellIndex c) {
    if (c.ix < c0 || c.ix > c1 || c.iy < r0 || c.iy > r1) return;
    const double x = field->coloured_fraction(c, t);
    image.at<std::uint16_t>(r1 - c.iy, c.ix - c0) =
        static_cast<std::uint16_t>(std::lround(std::clamp(x, 0.0, 1.0) * 65535.0));
  });
  std::vector<unsigned char> png;
  cv::imencode(".png", image, png);
  return png;
}

namespace {
void write_bytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  core::AtomicFile f(path);
  f.stream().write(reinterpret_cast<const char*>(bytes.data()),
                   static_cast<std::streamsize>(bytes.size()));
  f.commit();
}
}  // namespace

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
  if (!o.camera_dump.empty()) {
    if (o.camera_robot < 0 || o.camera_robot >= robots) {
      throw core::UsageError("--camera-robot: " + std::to_string(o.camera_robot) +
                             " is not a robot of this run (0.." + std::to_string(robots - 1) + ")");
    }
    if (o.camera_every < 1) throw core::UsageError("--camera-every: must be at least 1");
    std::error_code ec;
    std::filesystem::create_directories(o.camera_dump, ec);
    if (ec || !std::filesystem::is_directory(o.camera_dump)) {
      throw core::UsageError("--camera-dump: cannot create folder '" + o.camera_dump + "'");
    }
  }
  epuck::SwarmOptics optics{&models.uv, &models.camera};
  epuck::Swarm swarm(models.physics, models.arena, models.robot, models.scenario.start, setup,
                     &models.material, optics);

  std::unique_ptr<core::AtomicFile> trace;
  if (!o.trace_file.empty()) {
    trace = std::make_unique<core::AtomicFile>(o.trace_file);
    trace->stream() << kTraceHeader << '\n';
  }

  const long steps = std::lround(duration / models.physics.control_step);
  const auto control = [&](epuck::Epuck& r, double t) {
    r.set_wheels(o.wheel_left, o.wheel_right);
    r.set_uv(t < o.uv_for ? o.uv : epuck::UvMode::kNone);
  };
  cv::Mat camera_image;
  for (long k = 0; k < steps; ++k) {
    if (o.stop && o.stop->load(std::memory_order_relaxed)) throw core::Interrupted();
    swarm.step(control);
    if (!o.camera_dump.empty() && (k + 1) % o.camera_every == 0) {
      swarm.render_camera(o.camera_robot, camera_image);
      std::vector<unsigned char> png;
      cv::imencode(".png", camera_image, png);
      char name[64];
      std::snprintf(name, sizeof name, "robot%d-step%06ld.png", o.camera_robot, k + 1);
      write_bytes((std::filesystem::path(o.camera_dump) / name).string(), png);
    }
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
  if (!o.floor_out.empty()) write_bytes(o.floor_out, floor_png(swarm.world(), swarm.time()));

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
  j["floor_coloured_area_m2"] = swarm.coloured_area();
  return j;
}

}  // namespace habanero::app
