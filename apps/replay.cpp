#include "apps/replay.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include "apps/media.h"
#include "apps/progress.h"
#include "apps/recording.h"
#include "apps/render.h"
#include "apps/simulate.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/model.h"
#include "optics/uv_dose.h"
#include "optics/uv_footprint.h"
#include "photochromic/field.h"
#include "robots/epuck/swarm.h"
#include "sim/model_set.h"
#include "sim/pheromone_grid.h"

namespace habanero::app {

namespace {

// The trace from steps.csv: its rows after t = 0, first ten columns (the trace's, in the same
// shortest round-trip text), after the provenance lines.
std::string trace_text(const Recording& r, const std::string& path) {
  std::string out = r.header.value("provenance", "");
  out += kTraceHeader;
  out += '\n';
  std::size_t at = r.steps.find('\n');
  if (at == std::string::npos) throw core::UsageError(path + ": steps.csv has no header");
  long line = 1;
  while (++at < r.steps.size()) {
    ++line;
    const std::size_t end = r.steps.find('\n', at);
    if (end == std::string::npos) {
      throw core::UsageError(path + ": steps.csv:" + std::to_string(line) + ": incomplete line");
    }
    const std::string_view row(r.steps.data() + at, end - at);
    std::size_t comma = 0;
    int fields = 0;
    for (std::size_t k = 0; k < row.size() && fields < 10; ++k) {
      if (row[k] == ',') {
        ++fields;
        comma = k;
      }
    }
    if (fields < 10) {
      throw core::UsageError(path + ": steps.csv:" + std::to_string(line) +
                             ": fewer than 12 fields");
    }
    if (!row.starts_with("0,")) out.append(row.substr(0, comma)).push_back('\n');
    at = end;
  }
  return out;
}

// A run drawn from its recording: the poses, states and lights of steps.csv and lights.csv, the
// floor rebuilt (the physics profile's field dosed again along uv_paths.csv, the abstract
// profile's pheromone grid stamped again), for TopDownRenderer, which draws it exactly as the
// live run drew it.
class RecordedRun final : public automode::SwarmSimulation {
 public:
  RecordedRun(const Recording& r, const ModelSet& models, const std::string& path);

  int robots() const override { return robots_; }
  void read(int, automode::Rm41Input&, bool) override { unused("read"); }
  void write(int, const automode::Rm41Output&) override { unused("write"); }
  void step() override { unused("step"); }
  double time() const override { return times_[static_cast<std::size_t>(step_)]; }
  automode::RobotView view(int i) const override {
    return views_[static_cast<std::size_t>(step_ * robots_ + i)];
  }
  const world::ArenaModel& arena() const override { return arena_; }
  Eigen::Vector3d floor_rgb(const Eigen::Vector2d& p) const override {
    if (field_) {
      return arena_.reflectance_at(p) *
             photochromic::reflectance(field_->material(), coloured_fraction(p));
    }
    if (grid_) return grid_->rgb(arena_, p, step_);
    const double g = arena_.reflectance_at(p);
    return {g, g, g};
  }
  double floor_coloured_area() const override { return 0.0; }
  int warnings() const override { return 0; }

  long steps() const { return steps_; }
  /// Advances to step k + 1: the floor takes that step's doses or stamps.
  void advance();
  const std::vector<int>& states() const { return states_[static_cast<std::size_t>(step_)]; }

 private:
  [[noreturn]] static void unused(const char* what) {
    throw std::logic_error(std::string("a recorded run cannot ") + what);
  }
  double coloured_fraction(const Eigen::Vector2d& p) const {
    const auto cell = field_->cell_at(p);
    return cell ? field_->coloured_fraction(*cell, time()) : 0.0;
  }

  const ModelSet& models_;
  int robots_ = 0;
  long steps_ = 0, step_ = 0;
  std::vector<double> times_;
  std::vector<automode::RobotView> views_;  // [step * robots + robot], step 0 = t 0
  std::vector<std::vector<int>> states_;    // per step
  // The floor takes one step's doses from the robots' paths (physics profile).
  void dose(const std::vector<std::vector<core::Pose2>>& paths, double begin, double end);

  std::map<long, std::vector<std::vector<core::Pose2>>> paths_;  // step -> robot -> poses
  world::ArenaModel arena_;
  std::unique_ptr<photochromic::PhotochromicField> field_;
  std::unique_ptr<optics::UvFootprint> footprint_;
  optics::UvDoseSweep sweep_;
  optics::FloorGrid floor_grid_;
  std::vector<photochromic::CellDose> doses_;
  std::optional<automode::PheromoneGrid> grid_;
};

// The CSV text's rows split at commas. Only a block's name in lights.csv may be quoted (and hold
// commas): its rows are read by their first two fields and their last.
std::vector<std::vector<std::string_view>> csv_rows(const std::string& text, std::size_t fields,
                                                    const std::string& where) {
  std::vector<std::vector<std::string_view>> rows;
  std::size_t at = text.find('\n');
  long line = 1;
  while (at != std::string::npos && at + 1 < text.size()) {
    ++line;
    const std::size_t end = text.find('\n', at + 1);
    if (end == std::string::npos) {
      throw core::UsageError(where + ":" + std::to_string(line) + ": incomplete line");
    }
    std::string_view row(text.data() + at + 1, end - at - 1);
    std::vector<std::string_view> f;
    for (std::size_t k; (k = row.find(',')) != std::string_view::npos;) {
      f.push_back(row.substr(0, k));
      row.remove_prefix(k + 1);
    }
    f.push_back(row);
    if (f.size() < fields) {
      throw core::UsageError(where + ":" + std::to_string(line) + ": " + std::to_string(f.size()) +
                             " fields, " + std::to_string(fields) + " expected");
    }
    rows.push_back(std::move(f));
    at = end;
  }
  return rows;
}

double number(std::string_view text, const std::string& where) {
  const auto v = core::parse_number(text);
  if (!v) throw core::UsageError(where + ": '" + std::string(text) + "' is not a number");
  return *v;
}

world::LedColour colour_named(std::string_view name, const std::string& where) {
  for (const auto c : {world::LedColour::kOff, world::LedColour::kRed, world::LedColour::kGreen,
                       world::LedColour::kBlue, world::LedColour::kCyan, world::LedColour::kMagenta,
                       world::LedColour::kYellow, world::LedColour::kWhite}) {
    if (name == world::to_string(c)) return c;
  }
  throw core::UsageError(where + ": '" + std::string(name) + "' is not an LED colour");
}

RecordedRun::RecordedRun(const Recording& r, const ModelSet& models, const std::string& path)
    : models_(models), arena_(models.arena) {
  robots_ = r.header.value("robots", 0);
  steps_ = r.header.value("steps", 0L);
  const auto& radii = r.header["radii"];
  if (robots_ < 1 || steps_ < 0 || !radii.is_array() ||
      radii.size() != static_cast<std::size_t>(robots_)) {
    throw core::UsageError(path + ": recording.json: robots, steps or radii missing");
  }
  const auto rows = csv_rows(r.steps, 12, path + ": steps.csv");
  if (rows.size() != static_cast<std::size_t>((steps_ + 1) * robots_)) {
    throw core::UsageError(path + ": steps.csv has " + std::to_string(rows.size()) + " rows, " +
                           std::to_string((steps_ + 1) * robots_) + " expected");
  }
  views_.resize(rows.size());
  times_.resize(static_cast<std::size_t>(steps_ + 1));
  states_.resize(static_cast<std::size_t>(steps_ + 1));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& f = rows[k];
    const std::string where = path + ": steps.csv:" + std::to_string(k + 2);
    const auto step = k / static_cast<std::size_t>(robots_);
    const auto robot = static_cast<int>(k % static_cast<std::size_t>(robots_));
    if (f[1] != std::to_string(robot)) throw core::UsageError(where + ": robots out of order");
    times_[step] = number(f[0], where);
    auto& v = views_[k];
    v.position = {number(f[2], where), number(f[3], where)};
    v.z = number(f[4], where);
    v.yaw = number(f[5], where);
    v.pitch = number(f[6], where);
    v.roll = number(f[7], where);
    v.v_left = number(f[8], where);
    v.v_right = number(f[9], where);
    v.uv_leds = static_cast<int>(number(f[11], where));
    v.radius = radii[static_cast<std::size_t>(robot)].get<double>();
    if (!f[10].empty()) states_[step].push_back(static_cast<int>(number(f[10], where)));
  }
  // The lights: each block's colour at every step, as a schedule that gives it at step times.
  for (auto& b : arena_.boxes) b.schedule.clear();
  for (const auto& f : csv_rows(r.lights, 4, path + ": lights.csv")) {
    const std::string where = path + ": lights.csv";
    const auto block = static_cast<std::size_t>(number(f[1], where));
    if (block >= arena_.boxes.size())
      throw core::UsageError(where + ": no block " + std::string(f[1]));
    const double t = number(f[0], where);
    const auto c = colour_named(f.back(), where);
    if (t == 0.0) {
      arena_.boxes[block].initial_colour = c;
    } else {
      arena_.boxes[block].schedule.push_back({t, c});
    }
  }
  if (models.profile_kind == ProfileKind::kAbstract) {
    grid_ = automode::PheromoneGrid::of(arena_, models.abstract.pheromone_pitch);
    return;
  }
  if (r.uv_paths.empty()) {
    throw core::UsageError(path +
                           ": no uv_paths.csv: the physics profile's floor is drawn from "
                           "the paths the UV footprint was swept along");
  }
  field_ = std::make_unique<photochromic::PhotochromicField>(
      models.material, arena_.floor_x_min, arena_.floor_x_max, arena_.floor_y_min,
      arena_.floor_y_max, models.physics.floor_cell_size);
  field_->set_release(models.physics.floor_white_fraction, models.physics.floor_release_interval);
  footprint_ = std::make_unique<optics::UvFootprint>(
      models.uv, epuck::footprint_occluder(models.robot), models.physics.floor_cell_size);
  floor_grid_ = optics::FloorGrid::of(*field_);
  const double control = models.physics.control_step;
  for (const auto& f : csv_rows(r.uv_paths, 6, path + ": uv_paths.csv")) {
    const std::string where = path + ": uv_paths.csv";
    const long step = std::lround(number(f[0], where) / control);
    const auto robot = static_cast<std::size_t>(number(f[1], where));
    if (step < 1 || step > steps_ || robot >= static_cast<std::size_t>(robots_)) {
      throw core::UsageError(where + ": no step at t = " + std::string(f[0]) + " for robot " +
                             std::string(f[1]));
    }
    auto& paths = paths_[step];
    paths.resize(static_cast<std::size_t>(robots_));
    paths[robot].push_back({number(f[3], where), number(f[4], where), number(f[5], where)});
  }
}

void RecordedRun::advance() {
  ++step_;
  if (grid_) {
    // As AbstractSimulation::stamp_pheromone after the step's motion.
    if (step_ < models_.abstract.pheromone_stamp_from_step) return;
    const long until = step_ + models_.abstract.pheromone_timer;
    for (int i = 0; i < robots_; ++i) {
      const auto v = view(i);
      if (v.uv_leds == 0) continue;
      grid_->stamp(
          v.position,
          v.uv_leds == 9 ? models_.abstract.thick_stamp_radius : models_.abstract.thin_stamp_radius,
          until);
    }
    return;
  }
  // As Swarm::step: the world's clock counts sub-steps, the footprint is swept along every
  // laying robot's path and the floor takes the step's doses at once; then faded cells are
  // released, at every step.
  const int n = models_.physics.substeps_per_control_step();
  const double begin = static_cast<double>((step_ - 1) * n) * models_.physics.substep;
  const double end = static_cast<double>(step_ * n) * models_.physics.substep;
  const auto it = paths_.find(step_);
  if (it != paths_.end()) dose(it->second, begin, end);
  field_->release_faded(end);
}

void RecordedRun::dose(const std::vector<std::vector<core::Pose2>>& paths, double begin,
                       double end) {
  const int n = models_.physics.substeps_per_control_step();
  const double dt = (end - begin) / n;
  doses_.clear();
  for (int i = 0; i < robots_; ++i) {
    const auto v = view(i);
    if (v.uv_leds == 0) continue;
    const auto& path = paths[static_cast<std::size_t>(i)];
    const auto mode = v.uv_leds == 9 ? optics::UvMode::kThick : optics::UvMode::kThin;
    const auto kernel = footprint_->kernel(mode, v.pitch, v.roll);
    sweep_.sweep_path(*kernel, path, dt, floor_grid_, doses_);
  }
  if (!doses_.empty()) field_->expose(doses_, begin, end);
}

// The model set the recording was made with: its files as given then, refused if their
// content changed (model_hash).
ModelSet recorded_models(const Recording& r, const std::string& path) {
  const auto& s = r.header["sources"];
  if (!s.is_object()) throw core::UsageError(path + ": recording.json has no model sources");
  ModelSources sources;
  sources.models_dir = s.value("models_dir", std::string());
  sources.mission = s.value("mission", std::string());
  sources.profile = s.value("profile", std::string());
  sources.robot_file = s.value("robot_file", std::string());
  sources.physics_file = s.value("physics_file", std::string());
  sources.material_file = s.value("material_file", std::string());
  sources.overrides = s.value("overrides", std::vector<std::string>());
  sources.robot_overrides = s.value("robot_overrides", std::vector<std::vector<std::string>>());
  ModelSet models = load_model_set(sources);
  const std::string recorded = r.header.value("model_hash", "");
  if (models.hash != recorded) {
    throw core::UsageError(path +
                           ": the model files have changed since the run was recorded "
                           "(model_hash " +
                           models.hash + " now, " + recorded +
                           " then): pictures are drawn with the run's own models");
  }
  return models;
}

void draw_pictures(const ReplayOptions& o, const Recording& r) {
  const ModelSet models = recorded_models(r, o.recording);
  RecordedRun run(r, models, o.recording);
  const std::string provenance = r.header.value("provenance", "");
  // The outputs are opened before the work, as simulate opens them.
  std::unique_ptr<core::AtomicFile> snapshot;
  if (!o.snapshot.empty()) snapshot = std::make_unique<core::AtomicFile>(o.snapshot);
  TopDownRenderer renderer(run.arena(), 400.0, models.scenario.name);
  std::unique_ptr<VideoSink> video;
  if (!o.video.empty())
    video = std::make_unique<VideoSink>(o.video, renderer.size(), 30.0, provenance);
  cv::Mat frame;
  ProgressLine progress;
  const auto started = std::chrono::steady_clock::now();
  for (long k = 1; k <= run.steps(); ++k) {
    run.advance();
    if (!video) continue;
    renderer.draw(run, run.states(), frame);
    video->add(frame);
    if (o.progress && (k % 10 == 0 || k == run.steps())) {
      progress.show_steps("replay: video", k, run.steps(), started);
    }
  }
  if (snapshot) {
    renderer.draw(run, run.states(), frame);
    const auto png = encode_png(frame, provenance);
    snapshot->stream().write(reinterpret_cast<const char*>(png.data()),
                             static_cast<std::streamsize>(png.size()));
  }
  if (video) video->finish();
  if (snapshot) snapshot->commit();
}

std::string base64(const std::vector<unsigned char>& bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t k = 0; k < bytes.size(); k += 3) {
    const std::uint32_t n = (static_cast<std::uint32_t>(bytes[k]) << 16) |
                            (k + 1 < bytes.size() ? bytes[k + 1] << 8 : 0) |
                            (k + 2 < bytes.size() ? bytes[k + 2] : 0);
    out += kDigits[(n >> 18) & 63];
    out += kDigits[(n >> 12) & 63];
    out += k + 1 < bytes.size() ? kDigits[(n >> 6) & 63] : '=';
    out += k + 2 < bytes.size() ? kDigits[n & 63] : '=';
  }
  return out;
}

// A value the viewer draws, rounded to 0.1 mm or 0.1 mrad: the JSON text stays short.
double rounded(double v) { return std::round(v * 1e4) / 1e4; }

// The floor pictures of the run: the floor rebuilt step by step, a picture every
// `frame_every` steps (row 0 at the largest y, as the top-down renderer draws it).
nlohmann::json floor_frames(const Recording& r, const ModelSet& models, const std::string& path,
                            const ViewerOptions& o) {
  RecordedRun run(r, models, path);
  const auto& a = run.arena();
  const double w = a.floor_x_max - a.floor_x_min, h = a.floor_y_max - a.floor_y_min;
  const double pixel = std::max(w, h) / std::max(1, o.max_pixels);
  const int cols = std::max(1, static_cast<int>(std::ceil(w / pixel)));
  const int rows = std::max(1, static_cast<int>(std::ceil(h / pixel)));
  nlohmann::json floor = {{"x_min", a.floor_x_min}, {"y_max", a.floor_y_min + rows * pixel},
                          {"pixel", pixel},         {"width", cols},
                          {"height", rows},         {"frames", nlohmann::json::array()}};
  cv::Mat image(rows, cols, CV_8UC3);
  const auto picture = [&] {
    for (int row = 0; row < rows; ++row) {
      auto* out = image.ptr<cv::Vec3b>(row);
      for (int col = 0; col < cols; ++col) {
        const Eigen::Vector2d p(a.floor_x_min + (col + 0.5) * pixel,
                                a.floor_y_min + (rows - row - 0.5) * pixel);
        const Eigen::Vector3d rgb = run.floor_rgb(p).cwiseMin(1.0).cwiseMax(0.0);
        out[col] = cv::Vec3b(cv::saturate_cast<uchar>(rgb.z() * 255),
                             cv::saturate_cast<uchar>(rgb.y() * 255),
                             cv::saturate_cast<uchar>(rgb.x() * 255));
      }
    }
    floor["frames"].push_back({{"t", rounded(run.time())}, {"png", base64(encode_png(image))}});
  };
  picture();
  const long second = std::max(1L, std::lround(1.0 / models.physics.control_step));
  const long every = o.frame_every > 0 ? o.frame_every : std::max(second, (run.steps() + 89) / 90);
  for (long k = 1; k <= run.steps(); ++k) {
    run.advance();
    if (k % every == 0 || k == run.steps()) picture();
  }
  return floor;
}

}  // namespace

nlohmann::json viewer_json(const std::string& path, const ViewerOptions& o) {
  const Recording r = read_recording(path);
  nlohmann::json j;
  j["header"] = r.header;
  for (const char* key : {"sources", "provenance"}) j["header"].erase(key);
  const int robots = r.header.value("robots", 0);
  const long steps = r.header.value("steps", 0L);
  if (robots < 1 || steps < 0) {
    throw core::UsageError(path + ": recording.json: robots or steps missing");
  }
  const auto rows = csv_rows(r.steps, 12, path + ": steps.csv");
  if (rows.size() != static_cast<std::size_t>((steps + 1) * robots)) {
    throw core::UsageError(path + ": steps.csv has " + std::to_string(rows.size()) + " rows, " +
                           std::to_string((steps + 1) * robots) + " expected");
  }
  nlohmann::json t = nlohmann::json::array();
  std::vector<nlohmann::json> x(robots), y(robots), yaw(robots), state(robots), uv(robots);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& f = rows[k];
    const std::string where = path + ": steps.csv:" + std::to_string(k + 2);
    const auto i = k % static_cast<std::size_t>(robots);
    if (i == 0) t.push_back(number(f[0], where));
    x[i].push_back(rounded(number(f[2], where)));
    y[i].push_back(rounded(number(f[3], where)));
    yaw[i].push_back(rounded(number(f[5], where)));
    state[i].push_back(f[10].empty() ? -1 : static_cast<int>(number(f[10], where)));
    uv[i].push_back(static_cast<int>(number(f[11], where)));
  }
  j["t"] = std::move(t);
  j["robots"] = nlohmann::json::array();
  for (int i = 0; i < robots; ++i) {
    j["robots"].push_back({{"x", std::move(x[i])},
                           {"y", std::move(y[i])},
                           {"yaw", std::move(yaw[i])},
                           {"state", std::move(state[i])},
                           {"uv", std::move(uv[i])}});
  }
  j["lights"] = nlohmann::json::array();
  for (const auto& f : csv_rows(r.lights, 4, path + ": lights.csv")) {
    j["lights"].push_back({{"t", number(f[0], path + ": lights.csv")},
                           {"block", static_cast<int>(number(f[1], path + ": lights.csv"))},
                           {"colour", std::string(f.back())}});
  }
  nlohmann::json st = nlohmann::json::array(), sv = nlohmann::json::array();
  for (const auto& f : csv_rows(r.score, 2, path + ": score.csv")) {
    st.push_back(number(f[0], path + ": score.csv"));
    sv.push_back(number(f[1], path + ": score.csv"));
  }
  j["score"] = {{"t", std::move(st)}, {"value", std::move(sv)}};
  try {
    const ModelSet models = recorded_models(r, path);
    j["floor"] = floor_frames(r, models, path, o);
  } catch (const core::UsageError& e) {
    j["floor"] = nullptr;
    j["floor_note"] = e.what();
  } catch (const core::ModelError& e) {
    j["floor"] = nullptr;
    j["floor_note"] = path + ": the run's model files cannot be loaded: " + e.what();
  }
  return j;
}

nlohmann::json run_replay(const ReplayOptions& o) {
  // Outputs are opened first, so a path that cannot be written fails before any work.
  std::unique_ptr<core::AtomicFile> trace;
  if (!o.trace_file.empty()) trace = std::make_unique<core::AtomicFile>(o.trace_file);
  const Recording r = read_recording(o.recording);
  if (trace) trace->stream() << trace_text(r, o.recording);
  if (!o.video.empty() || !o.snapshot.empty()) draw_pictures(o, r);
  if (trace) trace->commit();
  nlohmann::json j;
  for (const char* key : {"mission", "profile", "seed", "robots", "steps", "duration", "score",
                          "cost", "objective", "sense", "model_hash", "version"}) {
    if (r.header.contains(key)) j[key] = r.header[key];
  }
  return j;
}

}  // namespace habanero::app
