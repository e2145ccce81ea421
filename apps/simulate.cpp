#include "apps/simulate.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/physics_plugin.h"
#include "apps/recording.h"
#include "apps/score.h"
#include "automode/fsm_string.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"

namespace habanero::app {

const char* const kTraceHeader = "t,robot,x,y,z,yaw,pitch,roll,v_left,v_right";

namespace {
void put(std::ostream& out, double v) { out << core::shortest_number(v); }
}  // namespace

void write_trace_row(std::ostream& out, const TraceRow& r) {
  put(out, r.t);
  out << ',' << r.robot;
  for (double v :
       {r.pose.x, r.pose.y, r.pose.z, r.pose.yaw, r.pose.pitch, r.pose.roll, r.v_left, r.v_right}) {
    out << ',';
    put(out, v);
  }
  out << '\n';
}

namespace {
// Every output path is checked before any work: a bad one fails in milliseconds, not after the
// run (when the trace was already written), and two outputs cannot be the same file.
void check_outputs(const SimulateOptions& o) {
  std::vector<std::pair<std::string, std::filesystem::path>> seen;
  for (const auto& [flag, path] :
       {std::pair<const char*, const std::string&>{"--trace", o.trace_file},
        {"--video", o.video},
        {"--snapshot", o.snapshot},
        {"--floor-out", o.floor_out},
        {"--tracking-out", o.tracking_out},
        {"--events-out", o.events_out}}) {
    if (path.empty()) continue;
    if (const auto problem = core::output_file_problem(path); !problem.empty()) {
      throw core::UsageError(std::string(flag) + ": " + problem);
    }
    std::error_code ec;
    auto target = std::filesystem::weakly_canonical(core::output_target(path), ec);
    if (ec) target = core::output_target(path);
    const bool device =
        std::filesystem::exists(target, ec) && !std::filesystem::is_regular_file(target, ec);
    for (const auto& [other, other_target] : seen) {
      if (!device && other_target == target) {
        throw core::UsageError(std::string(flag) + " '" + path + "' is the same file as " + other +
                               ": give each output its own file");
      }
    }
    seen.emplace_back(flag, target);
  }
}
}  // namespace

nlohmann::json run_simulate(const SimulateOptions& o, const TraceSink& extra_sink) {
  const auto started = std::chrono::steady_clock::now();
  check_outputs(o);
  const ModelSet models = load_model_set(o.sources);
  const auto& c = o.controller;
  if (c.kind == ControllerChoice::Kind::kWheels) {
    const double lim = models.robot.command_limit;
    for (double v : {c.left, c.right}) {
      if (!(std::abs(v) <= lim)) {
        throw core::UsageError("--wheels: " + std::to_string(v) +
                               " m/s is outside the commanded range [-" + std::to_string(lim) +
                               ", " + std::to_string(lim) + "] m/s of the robot model");
      }
    }
  }
  const int robots = o.run.robots.value_or(models.scenario.robots);
  if (!o.camera_dump.empty()) {
    if (o.camera_robot < 0 || o.camera_robot >= robots) {
      throw core::UsageError("--camera-robot: " + std::to_string(o.camera_robot) +
                             " is not a robot of this run (0.." + std::to_string(robots - 1) + ")");
    }
    if (o.camera_every < 1) throw core::UsageError("--camera-every: must be at least 1");
  }
  const bool physics = models.profile_kind == ProfileKind::kPhysics;
  if (!o.camera_dump.empty() && !physics) {
    throw core::UsageError("--camera-dump: only the physics profile renders images");
  }
  if (!o.floor_out.empty() && !physics) {
    throw core::UsageError("--floor-out: only the physics profile has a photochromic floor");
  }
  PreparedRun run = prepare_run(models, o.run, c.needs_camera());
  if (!o.camera_dump.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.camera_dump, ec);
    if (ec || !std::filesystem::is_directory(o.camera_dump)) {
      throw core::UsageError("--camera-dump: cannot create folder '" + o.camera_dump + "'");
    }
  }

  const std::string provenance = run_provenance("simulate", models, run, o.run);
  // The pictures (the physics plug-in draws them) open their files now, so a path that cannot
  // be written fails before the run.
  std::unique_ptr<RunPictures> pictures;
  if (!o.video.empty() || !o.snapshot.empty() || !o.floor_out.empty() || !o.camera_dump.empty()) {
    PictureRequest p;
    p.video = o.video;
    p.snapshot = o.snapshot;
    p.floor_out = o.floor_out;
    p.camera_dump = o.camera_dump;
    p.camera_robot = o.camera_robot;
    p.camera_every = o.camera_every;
    p.progress = o.progress;
    p.steps = run.steps;
    p.caption = models.scenario.name;
    p.provenance = provenance;
    pictures = physics_plugin().make_pictures(p, *run.sim);
  }
  std::unique_ptr<core::AtomicFile> trace;
  if (!o.trace_file.empty()) {
    trace = std::make_unique<core::AtomicFile>(o.trace_file);
    // Provenance first, as comment lines (the repository's CSV convention; R: read.csv(file,
    // comment.char = "#")): what ran, and every model file with the hash of its resolved content.
    trace->stream() << provenance << kTraceHeader << '\n';
  }
  // The tracking log: provenance comments, the header, every robot's pose at t = 0.
  std::unique_ptr<core::AtomicFile> tracking;
  if (!o.tracking_out.empty()) {
    tracking = std::make_unique<core::AtomicFile>(o.tracking_out);
    tracking->stream() << provenance << "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n";
  }
  // A log row's speeds are the ones commanded from that row on: a row waits for the next
  // step's speeds (the last rows keep the last step's).
  std::vector<std::string> pending_rows;
  const auto track = [&](const automode::SwarmSimulation& sim) {
    for (int i = 0; i < sim.robots(); ++i) {
      const auto v = sim.view(i);
      if (!pending_rows.empty()) {
        tracking->stream() << pending_rows[static_cast<std::size_t>(i)] << ','
                           << core::shortest_number(v.v_left) << ','
                           << core::shortest_number(v.v_right) << '\n';
      }
    }
    pending_rows.clear();
    for (int i = 0; i < sim.robots(); ++i) {
      const auto v = sim.view(i);
      pending_rows.push_back(core::shortest_number(sim.time()) + ",robot" + std::to_string(i) +
                             ',' + core::shortest_number(v.position.x()) + ',' +
                             core::shortest_number(v.position.y()) + ',' +
                             core::shortest_number(v.yaw));
    }
  };
  if (tracking) track(*run.sim);
  std::unique_ptr<core::AtomicFile> events_file;
  if (!o.events_out.empty()) events_file = std::make_unique<core::AtomicFile>(o.events_out);
  std::unique_ptr<RecordingWriter> recording;
  if (!o.record.empty()) {
    recording = std::make_unique<RecordingWriter>(o.record);
    recording->start(*run.sim);
  }
  std::vector<int> last_states;
  long step = 0;

  const auto record = recording ? recording_observer(*recording) : nullptr;
  const auto observer = [&](const automode::SwarmSimulation& sim, const std::vector<int>& states,
                            double score) {
    ++step;
    if (record) record(sim, states, score);
    last_states = states;
    // A video takes long (a frame per control step): the pictures show a progress line.
    if (pictures) pictures->step(sim, states, step);
    if (tracking) track(sim);
    if (trace || extra_sink) {
      for (int i = 0; i < sim.robots(); ++i) {
        const auto v = sim.view(i);
        const TraceRow row{
            sim.time(), i,
            epuck::Pose3{v.position.x(), v.position.y(), v.z, v.yaw, v.pitch, v.roll}, v.v_left,
            v.v_right};
        if (trace) write_trace_row(trace->stream(), row);
        if (extra_sink) extra_sink(row);
      }
    }
  };
  const auto result =
      automode::run_mission(*run.sim, models.mission.objective, run.events,
                            controller_factory(c, models), o.run.seed, run.steps, observer, o.stop);
  if (recording) {
    recording->finish(recording_header(models, o.sources, o.run, run, c, result, provenance),
                      run.sim->arena());
  }
  // The pictures and the video (each produced before it is renamed into place).
  if (pictures) pictures->finish(*run.sim, last_states);
  if (tracking) {
    // The last rows, with the last step's speeds.
    for (int i = 0; i < run.sim->robots(); ++i) {
      const auto v = run.sim->view(i);
      tracking->stream() << pending_rows[static_cast<std::size_t>(i)] << ','
                         << core::shortest_number(v.v_left) << ','
                         << core::shortest_number(v.v_right) << '\n';
    }
  }
  if (events_file) {
    const std::string block =
        run.events.stop_block >= 0
            ? models.arena.boxes[static_cast<std::size_t>(run.events.stop_block)].name
            : std::string();
    events_file->stream() << provenance << events_csv(models, run.events.event_time, block);
  }
  if (trace) trace->commit();
  if (tracking) tracking->commit();
  if (events_file) events_file->commit();
  if (recording) recording->commit();

  // Every warning, for whoever reads stderr and in --json's warning_messages: the models'
  // unusual values, what the world counted (numerical trouble, e.g. ODE's solver messages,
  // with its time) and the run's health (automode::RunResult::health).
  std::vector<std::string> messages = models.warnings;
  messages.insert(messages.end(), run.warnings.begin(), run.warnings.end());
  for (const auto& w : run.sim->world_messages()) {
    std::cerr << "simulate: warning: " << w << "\n";
    messages.push_back(w);
  }
  messages.insert(messages.end(), result.health.begin(), result.health.end());
  if (o.warnings_to_stderr) {
    for (const auto& w : models.warnings) std::cerr << "simulate: warning: " << w << "\n";
    for (const auto& w : run.warnings) std::cerr << "simulate: warning: " << w << "\n";
    for (const auto& w : result.health) std::cerr << "simulate: warning: " << w << "\n";
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  nlohmann::json j;
  j["mission"] = models.scenario.name;
  j["seed"] = o.run.seed;
  j["score"] = result.score;
  j["objective"] = models.mission.objective.kind;
  j["sense"] = automode::to_string(models.mission.objective.sense);
  j["cost"] = result.cost;
  j["steps"] = result.steps;
  j["robots"] = run.robots;
  j["duration"] = static_cast<double>(run.steps) * models.physics.control_step;
  j["noise"] = o.run.noise;
  j["wall_seconds"] = wall;
  j["warnings"] = result.warnings + static_cast<int>(models.warnings.size() + run.warnings.size());
  j["warning_messages"] = messages;
  // Sub-steps ODE's solver failed and the world redid with the wheels' other friction bound.
  j["redone_substeps"] = run.sim->redone_substeps();
  j["model_hash"] = models.hash;
  // The resolved model set: every file the profile uses, with the hash of its content after
  // --set (model_hash combines them).
  j["models"] = nlohmann::json::array();
  for (const auto& f : models.files) {
    j["models"].push_back({{"model", f.model}, {"file", f.file}, {"hash", f.hash}});
  }
  j["profile"] = run.profile;
  j["floor_coloured_area_m2"] = result.floor_coloured_area;
  // The photochromic field's cells: stored at the end, and released after fading to white
  // (physics.floor_field.white_fraction); 0 in the abstract profile.
  j["floor_cells_stored"] = run.sim->floor_cells_stored();
  j["floor_cells_released"] = run.sim->floor_cells_released();
  return j;
}

}  // namespace habanero::app
