#include "apps/recording.h"

#include <dlfcn.h>

#include <cstdio>
#include <filesystem>
#include <mutex>
#include <utility>

#include "apps/plugin.h"
#include "automode/fsm_string.h"
#include "core/error.h"
#include "core/format.h"

namespace habanero::app {

namespace {

using core::shortest_number;

// A table larger than this is not a recording's (8 robots x 180 s take about 2 MB in all).
constexpr unsigned long long kMaxEntryBytes = 1ULL << 30;

// The ZIP plug-in (apps/zip_plugin.cpp), loaded on first use. HABANERO_ZIP_PLUGIN: the path
// CMake built it at (apps/plugin.h).
struct ZipPlugin {
  bool (*write)(const std::vector<std::pair<std::string, std::string>>*,
                std::vector<unsigned char>*, std::string*) = nullptr;
  bool (*read)(const char*, const std::vector<std::pair<std::string, bool>>*, unsigned long long,
               std::vector<std::string>*, std::string*) = nullptr;
};

const ZipPlugin& zip_plugin() {
  static std::once_flag once;
  static ZipPlugin p;
  static std::string error;
  std::call_once(once, [] {
    void* handle =
        open_plugin("libhabanero_zip.so", HABANERO_ZIP_PLUGIN, RTLD_NOW | RTLD_LOCAL, error);
    if (!handle) return;
    bind_plugin_function(handle, "habanero_zip_write", p.write, error);
    bind_plugin_function(handle, "habanero_zip_read", p.read, error);
  });
  if (!p.write || !p.read) {
    throw core::UsageError("cannot load the ZIP plug-in (recordings):" + error);
  }
  return p;
}

// The bytes of a ZIP archive (deflate) holding `files` in this order.
std::vector<unsigned char> zip_archive(
    const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<unsigned char> out;
  std::string error;
  if (!zip_plugin().write(&files, &out, &error)) throw core::UsageError("recording: " + error);
  return out;
}

}  // namespace

RecordingWriter::RecordingWriter(const std::string& path)
    : path_(path), file_(std::make_unique<core::AtomicFile>(path)) {
  zip_plugin();  // a plug-in that cannot be loaded fails before the run, not after it
  steps_ << "t,robot,x,y,z,yaw,pitch,roll,v_left,v_right,state,uv_leds\n";
  lights_ << "t,block,name,colour\n";
  score_ << "t,score\n";
  uv_paths_ << "t,robot,k,x,y,yaw\n";
}

void RecordingWriter::rows(const automode::SwarmSimulation& sim, const std::vector<int>* states) {
  const std::string t = shortest_number(sim.time());
  for (int i = 0; i < sim.robots(); ++i) {
    const auto v = sim.view(i);
    steps_ << t << ',' << i;
    for (double x :
         {v.position.x(), v.position.y(), v.z, v.yaw, v.pitch, v.roll, v.v_left, v.v_right}) {
      steps_ << ',' << shortest_number(x);
    }
    steps_ << ',';
    if (states != nullptr && i < static_cast<int>(states->size())) {
      steps_ << (*states)[static_cast<std::size_t>(i)];
    }
    steps_ << ',' << v.uv_leds << '\n';
  }
}

void RecordingWriter::lights(const automode::SwarmSimulation& sim) {
  const auto& boxes = sim.arena().boxes;
  colour_.resize(boxes.size(), world::LedColour::kOff);
  const double t = sim.time();
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    if (!boxes[k].has_leds) continue;
    const auto c = boxes[k].colour_at(t);
    if (step_ > 0 && c == colour_[k]) continue;
    colour_[k] = c;
    lights_ << shortest_number(t) << ',' << k << ',' << core::csv_field(boxes[k].name) << ','
            << world::to_string(c) << '\n';
  }
}

void RecordingWriter::start(const automode::SwarmSimulation& sim) {
  rows(sim, nullptr);
  lights(sim);
}

void RecordingWriter::step(const automode::SwarmSimulation& sim, const std::vector<int>& states,
                           double score, const std::vector<std::vector<core::Pose2>>& uv_paths) {
  ++step_;
  rows(sim, &states);
  lights(sim);
  const std::string t = shortest_number(sim.time());
  score_ << t << ',' << shortest_number(score) << '\n';
  for (std::size_t i = 0; i < uv_paths.size(); ++i) {
    if (sim.view(static_cast<int>(i)).uv_leds == 0) continue;
    for (std::size_t k = 0; k < uv_paths[i].size(); ++k) {
      const auto& p = uv_paths[i][k];
      uv_paths_ << t << ',' << i << ',' << k << ',' << shortest_number(p.x) << ','
                << shortest_number(p.y) << ',' << shortest_number(p.yaw) << '\n';
    }
  }
}

void RecordingWriter::finish(nlohmann::json header, const world::ArenaModel& arena) {
  header["format"] = "habanero-recording";
  header["version"] = kRecordingVersion;
  header["steps"] = step_;
  nlohmann::json a = {{"floor",
                       {{"x_min", arena.floor_x_min},
                        {"x_max", arena.floor_x_max},
                        {"y_min", arena.floor_y_min},
                        {"y_max", arena.floor_y_max}}},
                      {"boxes", nlohmann::json::array()},
                      {"cylinders", nlohmann::json::array()}};
  for (const auto& b : arena.boxes) {
    a["boxes"].push_back({{"name", b.name},
                          {"x", b.x},
                          {"y", b.y},
                          {"yaw", b.yaw},
                          {"size_x", b.size_x},
                          {"size_y", b.size_y},
                          {"has_leds", b.has_leds}});
  }
  for (const auto& c : arena.cylinders) {
    a["cylinders"].push_back({{"x", c.x}, {"y", c.y}, {"radius", c.radius}});
  }
  header["arena"] = std::move(a);
  header["tables"] = {kRecordingSteps, kRecordingLights, kRecordingScore, kRecordingUvPaths};
  const auto bytes = zip_archive({{kRecordingHeader, header.dump(2) + "\n"},
                                  {kRecordingSteps, steps_.str()},
                                  {kRecordingLights, lights_.str()},
                                  {kRecordingScore, score_.str()},
                                  {kRecordingUvPaths, uv_paths_.str()}});
  file_->stream().write(reinterpret_cast<const char*>(bytes.data()),
                        static_cast<std::streamsize>(bytes.size()));
}

void RecordingWriter::commit() { file_->commit(); }

std::string run_provenance(const std::string& command, const ModelSet& models,
                           const PreparedRun& run, const RunSetup& setup) {
  std::ostringstream p;
  p << "# habanero " << command << ": mission " << models.scenario.name << ", profile "
    << run.profile << ", seed " << setup.seed << ", noise " << (setup.noise ? "on" : "off")
    << ", robots " << run.robots << ", model_hash " << models.hash << "\n";
  for (const auto& f : models.files)
    p << "# model " << f.model << " " << f.hash << " " << f.file << "\n";
  return p.str();
}

nlohmann::json recording_header(const ModelSet& models, const ModelSources& sources,
                                const RunSetup& setup, const PreparedRun& run,
                                const ControllerChoice& c, const automode::RunResult& result,
                                const std::string& provenance) {
  const ModelSources s = with_absolute_paths(sources);
  nlohmann::json header = {
      {"mission", models.scenario.name},
      {"profile", run.profile},
      {"seed", std::to_string(setup.seed)},
      {"noise", setup.noise},
      {"robots", run.robots},
      {"control_step", models.physics.control_step},
      {"duration", static_cast<double>(run.steps) * models.physics.control_step},
      {"model_hash", models.hash},
      {"models", nlohmann::json::array()},
      {"objective", models.mission.objective.kind},
      {"sense", automode::to_string(models.mission.objective.sense)},
      {"score", result.score},
      {"cost", result.cost},
      {"provenance", provenance},
      // What replay needs to draw the run: the model files as given (checked against
      // model_hash) and each robot's radius as drawn.
      {"sources",
       {{"models_dir", s.models_dir.string()},
        {"mission", s.mission},
        {"profile", s.profile},
        {"robot_file", s.robot_file.string()},
        {"physics_file", s.physics_file.string()},
        {"material_file", s.material_file.string()},
        {"overrides", sources.overrides},
        {"robot_overrides", sources.robot_overrides}}},
      {"radii", nlohmann::json::array()}};
  for (int i = 0; i < run.sim->robots(); ++i) header["radii"].push_back(run.sim->view(i).radius);
  for (const auto& f : models.files) {
    header["models"].push_back({{"model", f.model}, {"file", f.file}, {"hash", f.hash}});
  }
  if (c.kind == ControllerChoice::Kind::kFsm) {
    header["controller"] = {{"kind", "fsm"}, {"fsm", automode::to_fsm_string(c.fsm)}};
  } else {
    header["controller"] = {{"kind", c.kind == ControllerChoice::Kind::kNetwork      ? "network"
                                     : c.kind == ControllerChoice::Kind::kRandomWalk ? "random-walk"
                                                                                     : "wheels"}};
  }
  return header;
}

automode::StepObserver recording_observer(RecordingWriter& writer) {
  return [&writer](const automode::SwarmSimulation& s, const std::vector<int>& states,
                   double score) { writer.step(s, states, score, s.last_uv_paths()); };
}

Recording read_recording(const std::string& path) {
  const std::vector<std::pair<std::string, bool>> names = {{kRecordingHeader, true},
                                                           {kRecordingSteps, true},
                                                           {kRecordingLights, true},
                                                           {kRecordingScore, true},
                                                           {kRecordingUvPaths, false}};
  std::vector<std::string> tables;
  std::string error;
  if (!zip_plugin().read(path.c_str(), &names, kMaxEntryBytes, &tables, &error)) {
    throw core::UsageError(path + ": " + error);
  }
  Recording r;
  const std::string header = std::move(tables[0]);
  r.steps = std::move(tables[1]);
  r.lights = std::move(tables[2]);
  r.score = std::move(tables[3]);
  r.uv_paths = std::move(tables[4]);
  try {
    r.header = nlohmann::json::parse(header);
  } catch (const std::exception& e) {
    throw core::UsageError(path + ": " + kRecordingHeader + " is not JSON (" + e.what() + ")");
  }
  if (!r.header.is_object() || r.header.value("format", "") != "habanero-recording" ||
      !r.header.contains("version") || !r.header["version"].is_number_integer()) {
    throw core::UsageError(path + ": " + kRecordingHeader +
                           " is not a habanero recording's header");
  }
  if (r.header["version"].get<int>() > kRecordingVersion) {
    throw core::UsageError(path + ": recording format version " +
                           std::to_string(r.header["version"].get<int>()) +
                           "; this program reads " + "up to version " +
                           std::to_string(kRecordingVersion) + " (a newer habanero wrote it)");
  }
  return r;
}

}  // namespace habanero::app
