#include "apps/recording.h"

#include <zip.h>

#include <cstdio>
#include <filesystem>

#include "automode/fsm_string.h"
#include "core/error.h"
#include "core/format.h"
#include "sim/physics_sim.h"

namespace habanero::app {

namespace {

using core::shortest_number;

// Every entry gets this modification time (1980-01-01, the ZIP format's epoch), so that the
// same run gives the same bytes.
constexpr time_t kEntryTime = 315532800;
// A table larger than this is not a recording's (8 robots x 180 s take about 2 MB in all).
constexpr zip_uint64_t kMaxEntryBytes = 1ULL << 30;

std::string zip_problem(zip_error_t* error) {
  const std::string text = zip_error_strerror(error);
  zip_error_fini(error);
  return text;
}

// The bytes of a ZIP archive (deflate) holding `files` in this order.
std::vector<unsigned char> zip_archive(
    const std::vector<std::pair<std::string, std::string>>& files) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &error);
  if (buffer == nullptr) throw core::UsageError("recording: " + zip_problem(&error));
  zip_t* archive = zip_open_from_source(buffer, ZIP_TRUNCATE, &error);
  if (archive == nullptr) {
    zip_source_free(buffer);
    throw core::UsageError("recording: " + zip_problem(&error));
  }
  zip_source_keep(buffer);  // read back after zip_close
  const auto fail = [&](const std::string& what) {
    const std::string message = "recording: " + what + ": " + zip_strerror(archive);
    zip_discard(archive);
    zip_source_free(buffer);
    throw core::UsageError(message);
  };
  for (const auto& [name, data] : files) {
    zip_source_t* source = zip_source_buffer(archive, data.data(), data.size(), 0);
    if (source == nullptr) fail(name);
    const zip_int64_t index = zip_file_add(archive, name.c_str(), source, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      zip_source_free(source);
      fail(name);
    }
    const auto i = static_cast<zip_uint64_t>(index);
    if (zip_set_file_compression(archive, i, ZIP_CM_DEFLATE, 9) < 0 ||
        zip_file_set_mtime(archive, i, kEntryTime, 0) < 0) {
      fail(name);
    }
  }
  if (zip_close(archive) < 0) fail("writing the archive");
  std::vector<unsigned char> out;
  if (zip_source_open(buffer) == 0) {
    zip_source_seek(buffer, 0, SEEK_END);
    const zip_int64_t size = zip_source_tell(buffer);
    zip_source_seek(buffer, 0, SEEK_SET);
    out.resize(static_cast<std::size_t>(std::max<zip_int64_t>(size, 0)));
    const zip_int64_t got = zip_source_read(buffer, out.data(), out.size());
    zip_source_close(buffer);
    if (got != size) out.clear();
  }
  zip_source_free(buffer);
  if (out.empty()) throw core::UsageError("recording: cannot read back the archive written");
  return out;
}

}  // namespace

RecordingWriter::RecordingWriter(const std::string& path)
    : path_(path), file_(std::make_unique<core::AtomicFile>(path)) {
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

automode::StepObserver recording_observer(RecordingWriter& writer, automode::SwarmSimulation& sim) {
  auto* physics = dynamic_cast<automode::PhysicsSimulation*>(&sim);
  return [&writer, physics](const automode::SwarmSimulation& s, const std::vector<int>& states,
                            double score) {
    static const std::vector<std::vector<core::Pose2>> kNoPaths;
    writer.step(s, states, score, physics ? physics->swarm().last_uv_paths() : kNoPaths);
  };
}

Recording read_recording(const std::string& path) {
  int code = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_RDONLY, &code);
  if (archive == nullptr) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    throw core::UsageError(path + ": not a recording (" + zip_problem(&error) + ")");
  }
  const auto read = [&](const char* name, bool required) -> std::string {
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat(archive, name, 0, &st) < 0) {
      if (!required) return {};
      zip_close(archive);
      throw core::UsageError(path + ": not a recording (no " + name + " in the archive)");
    }
    if (st.size > kMaxEntryBytes) {
      zip_close(archive);
      throw core::UsageError(path + ": " + name + " is " + std::to_string(st.size) +
                             " bytes, more than a recording holds");
    }
    zip_file_t* f = zip_fopen(archive, name, 0);
    std::string data(static_cast<std::size_t>(st.size), '\0');
    const zip_int64_t got = f == nullptr ? -1 : zip_fread(f, data.data(), st.size);
    if (f != nullptr) zip_fclose(f);
    if (got < 0 || static_cast<zip_uint64_t>(got) != st.size) {
      zip_close(archive);
      throw core::UsageError(path + ": " + name + " is damaged in the archive");
    }
    return data;
  };
  Recording r;
  const std::string header = read(kRecordingHeader, true);
  r.steps = read(kRecordingSteps, true);
  r.lights = read(kRecordingLights, true);
  r.score = read(kRecordingScore, true);
  r.uv_paths = read(kRecordingUvPaths, false);
  zip_close(archive);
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
