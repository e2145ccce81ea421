#include "core/format.h"
#include "calibration/floor_data.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "core/model.h"
#include "core/random.h"
#include "optics/uv_module.h"

namespace habanero::calibration {

namespace {

std::string hex(std::uint64_t v) { return "0x" + core::hex64(v); }

std::string format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

// Column vocabulary shared by the spot table and the exposure log. The first unit of each is
// the documented one; the others are common spellings converted to SI on reading.
const ColumnSpec& time_spec() {
  static const ColumnSpec spec{"time", {{"s", 1.0}, {"ms", 1e-3}}, true};
  return spec;
}
const ColumnSpec& spot_spec() {
  static const ColumnSpec spec{"spot", {{"", 1.0}}, true};
  return spec;
}
// 1 mW/cm^2 = 10 W/m^2: UV radiometers usually read mW/cm^2.
const ColumnSpec& irradiance_spec() {
  static const ColumnSpec spec{"irradiance", {{"W_m2", 1.0}, {"mW_cm2", 10.0}}, false};
  return spec;
}
const ColumnSpec& pwm_spec() {
  static const ColumnSpec spec{"pwm", {{"", 1.0}}, false};
  return spec;
}
const ColumnSpec& distance_spec() {
  static const ColumnSpec spec{"distance", {{"m", 1.0}, {"mm", 1e-3}}, false};
  return spec;
}
// Colour columns: the unit suffix says what the value measures (FloorObservable order).
ColumnSpec colour_spec(std::string_view channel) {
  return {channel, {{"", 1.0}, {"linear", 1.0}, {"reflectance", 1.0}, {"density", 1.0}}, false};
}
constexpr const char* kChannelNames[kChannels] = {"r", "g", "b"};

// Irradiance of a row: given directly, or converted from LED duty and distance.
class IrradianceColumns {
 public:
  // Indices into a spec list where specs[first] is irradiance, then pwm, then distance.
  IrradianceColumns(const CsvTable& table, const std::vector<ColumnMatch>& m, std::size_t first,
                    const PointSourceLed* led, ProblemList& problems)
      : direct_(m[first]), pwm_(m[first + 1]), distance_(m[first + 2]), led_(led) {
    const std::string here = table.at(table.header_line);
    const bool point_source = pwm_.present() || distance_.present();
    if (direct_.present() && point_source) {
      problems.add(here + "give either irradiance_W_m2 or pwm + distance_m, not both");
    } else if (!direct_.present() && !point_source) {
      problems.add(here + "missing column 'irradiance_W_m2' (or 'pwm' and 'distance_m')");
    } else if (point_source && !(pwm_.present() && distance_.present())) {
      problems.add(here + "missing column '" + std::string(pwm_.present() ? "distance_m" : "pwm") +
                   "': pwm and distance_m come together");
    } else if (point_source && led_ == nullptr) {
      problems.add(here +
                   "pwm + distance_m need an LED model (the UV module file) to convert "
                   "to irradiance");
    }
    ok_ = problems.empty();
  }

  std::optional<double> read(const CsvTable& table, const CsvRow& row,
                             ProblemList& problems) const {
    if (!ok_) return std::nullopt;
    if (direct_.present()) {
      const auto e = cell_number(table, row, direct_, problems);
      if (e && *e < 0) {
        problems.add(table.at(row.line) + "column '" + table.header[direct_.index] +
                     "': " + row.cells[direct_.index] + " must be >= 0");
        return std::nullopt;
      }
      return e;
    }
    const auto pwm = cell_number(table, row, pwm_, problems);
    const auto distance = cell_number(table, row, distance_, problems);
    if (!pwm || !distance) return std::nullopt;
    if (*pwm < 0 || *pwm > optics::kUvPwmFullScale) {
      problems.add(table.at(row.line) + "column 'pwm': " + row.cells[pwm_.index] +
                   " must be in [0, 255]");
      return std::nullopt;
    }
    if (*distance < 0) {
      problems.add(table.at(row.line) + "column '" + table.header[distance_.index] +
                   "': " + row.cells[distance_.index] + " must be >= 0");
      return std::nullopt;
    }
    return led_->irradiance(*pwm, *distance);
  }

 private:
  ColumnMatch direct_, pwm_, distance_;
  const PointSourceLed* led_;
  bool ok_ = false;
};

// Checks that a spot's (or robot's) times increase, remembering the previous line.
class TimeOrder {
 public:
  void check(const CsvTable& table, const std::string& who, const std::string& label, double time,
             int line, ProblemList& problems) {
    auto [it, fresh] = last_.try_emplace(label, Last{time, line});
    if (fresh) return;
    if (!(time > it->second.time)) {
      problems.add(table.at(line) + "time " + format(time) + " s of " + who + " '" + label +
                   "' is not after " + format(it->second.time) + " s at line " +
                   std::to_string(it->second.line) + " (times must increase per " + who + ")");
    }
    it->second = {time, line};
  }

 private:
  struct Last {
    double time;
    int line;
  };
  std::map<std::string, Last> last_;
};

std::uint64_t hash_file(const std::filesystem::path& path, std::uint64_t basis) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::UsageError(path.string() + ": cannot open file");
  std::vector<char> buffer(1 << 16);
  std::uint64_t h = basis;
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto n = in.gcount();
    if (n > 0) h = core::fnv1a64(std::string_view(buffer.data(), static_cast<std::size_t>(n)), h);
  }
  return h;
}

constexpr std::uint64_t kFnvBasis = 0xcbf29ce484222325ULL;

// Marks clipped 8-bit values as unobserved: a clipped pixel says only "at least this bright".
void drop_clipped(FloorData& data) {
  if (data.observable != FloorObservable::kSrgb8 && data.observable != FloorObservable::kLinear8)
    return;
  for (auto& spot : data.spots) {
    for (auto& s : spot.samples) {
      for (int c = 0; c < kChannels; ++c) {
        if (s.observed[c] && (s.value[c] <= 0.0 || s.value[c] >= 255.0)) {
          s.observed[c] = false;
          ++data.saturated;
        }
      }
    }
  }
}

}  // namespace

std::string_view observable_unit(FloorObservable observable) {
  switch (observable) {
    case FloorObservable::kSrgb8:
      return "sRGB counts";
    case FloorObservable::kLinear8:
      return "linear counts";
    case FloorObservable::kReflectance:
      return "reflectance";
    case FloorObservable::kDensity:
      return "optical density";
  }
  return "";
}

double FloorSpot::irradiance_at(double t) const {
  const auto it = std::upper_bound(schedule.begin(), schedule.end(), t,
                                   [](double v, const IrradianceStep& s) { return v < s.start; });
  return it == schedule.begin() ? 0.0 : std::prev(it)->irradiance;
}

double FloorSpot::start_time() const {
  double t = samples.empty() ? schedule.front().start : samples.front().time;
  if (!schedule.empty()) t = std::min(t, schedule.front().start);
  return t;
}

std::size_t FloorData::observation_count() const {
  std::size_t n = 0;
  for (const auto& spot : spots) {
    for (const auto& s : spot.samples) {
      for (int c = 0; c < kChannels; ++c) n += s.observed[c] ? 1 : 0;
    }
  }
  return n;
}

double PointSourceLed::irradiance(double pwm, double distance) const {
  const double m = optics::lambertian_order(half_angle);
  const double on_axis = optics::on_axis_intensity(power * pwm / optics::kUvPwmFullScale, m);
  return optics::floor_irradiance(Eigen::Vector3d(0.0, 0.0, height), Eigen::Vector3d(0, 0, -1),
                                  on_axis, m, Eigen::Vector2d(distance, 0.0));
}

PointSourceLed load_point_source_led(const std::filesystem::path& uv_module_file, int led_id) {
  const auto document = core::ModelDocument::load_file(uv_module_file);
  const auto module = optics::load_uv_module_model(document);
  const optics::UvLed* led = module.led(led_id);
  if (led == nullptr) {
    std::string ids;
    for (const auto& l : module.leds) ids += (ids.empty() ? "" : " ") + std::to_string(l.id);
    throw core::ModelError(uv_module_file.string() + ": no LED with id " + std::to_string(led_id) +
                           " (ids: " + ids + ")");
  }
  if (led->axis.z() > -0.999) {
    throw core::ModelError(led->origin + ": LED " + std::to_string(led_id) +
                           " is not pointing straight down; a distance alone does not place "
                           "a spot in a tilted beam");
  }
  return {led->power, led->half_angle, led->position.z(), led->origin};
}

bool table_needs_led(const CsvTable& table) {
  return std::find(table.header.begin(), table.header.end(), "pwm") != table.header.end();
}

FloorData parse_floor_table(const CsvTable& table, const PointSourceLed* led) {
  ProblemList problems;
  std::vector<ColumnSpec> specs = {time_spec(), spot_spec(), irradiance_spec(), pwm_spec(),
                                   distance_spec()};
  constexpr std::size_t kFirstColour = 5;
  for (const char* c : kChannelNames) specs.push_back(colour_spec(c));
  const auto m = match_columns(table, specs, problems);

  FloorData data;
  data.description = "floor spot table " + table.file;
  data.sources = {table.file + " (FNV-1a " + hex(table.content_hash) + ")"};
  data.hash = table.content_hash;
  int family = -1;
  for (int c = 0; c < kChannels; ++c) {
    const ColumnMatch& col = m[kFirstColour + c];
    if (!col.present()) continue;
    data.channels[c] = true;
    if (family >= 0 && col.unit != family) {
      problems.add(table.at(table.header_line) + "column '" + table.header[col.index] +
                   "' measures something else than the other colour columns (use one of r/g/b, "
                   "*_linear, *_reflectance or *_density for all)");
    }
    family = std::max(family, col.unit);
  }
  if (family < 0) {
    problems.add(table.at(table.header_line) +
                 "missing colour columns: need r, g, b (or *_linear, *_reflectance, *_density)");
  }
  problems.throw_if_any();
  data.observable = static_cast<FloorObservable>(family);
  const IrradianceColumns irradiance(table, m, 2, led, problems);
  problems.throw_if_any();

  std::map<std::string, std::size_t> index_of;
  std::map<std::string, int> first_line;
  TimeOrder order;
  for (const CsvRow& row : table.rows) {
    const auto time = cell_number(table, row, m[0], problems);
    const auto spot = cell_label(table, row, m[1], problems);
    const auto e = irradiance.read(table, row, problems);
    FloorSample sample;
    sample.line = row.line;
    bool any = false;
    for (int c = 0; c < kChannels; ++c) {
      const ColumnMatch& col = m[kFirstColour + c];
      if (!col.present()) continue;
      const auto v = cell_number(table, row, col, problems, /*allow_empty=*/true);
      if (!v) continue;
      const bool counts = data.observable == FloorObservable::kSrgb8 ||
                          data.observable == FloorObservable::kLinear8;
      const bool reflectance = data.observable == FloorObservable::kReflectance;
      if ((counts && (*v < 0 || *v > 255)) || (reflectance && (*v < 0 || *v > 1))) {
        problems.add(table.at(row.line) + "column '" + table.header[col.index] +
                     "': " + row.cells[col.index] +
                     (counts ? " must be in [0, 255]" : " must be in [0, 1]"));
        continue;
      }
      sample.value[c] = *v;
      sample.observed[c] = true;
      any = true;
    }
    if (!time || !spot || !e) continue;
    order.check(table, "spot", *spot, *time, row.line, problems);
    auto [it, fresh] = index_of.try_emplace(*spot, data.spots.size());
    if (fresh) {
      data.spots.push_back({*spot, {}, {}});
      first_line[*spot] = row.line;
    }
    FloorSpot& s = data.spots[it->second];
    sample.time = *time;
    if (any) s.samples.push_back(sample);
    if (s.schedule.empty() ? *e != 0.0 : s.schedule.back().irradiance != *e) {
      s.schedule.push_back({*time, *e});
    }
  }
  problems.throw_if_any();
  for (const auto& s : data.spots) {
    if (s.samples.empty()) {
      problems.add(table.at(first_line[s.name]) + "spot '" + s.name + "' has no colour values");
    }
  }
  problems.throw_if_any();
  drop_clipped(data);
  return data;
}

FloorData load_floor_table(const std::filesystem::path& path, const PointSourceLed* led) {
  return parse_floor_table(read_csv(path), led);
}

std::vector<SpotRegion> parse_regions(const CsvTable& table) {
  ProblemList problems;
  const std::vector<ColumnSpec> specs = {spot_spec(),
                                         {"x", {{"", 1.0}, {"px", 1.0}}, true},
                                         {"y", {{"", 1.0}, {"px", 1.0}}, true},
                                         {"w", {{"", 1.0}, {"px", 1.0}}, true},
                                         {"h", {{"", 1.0}, {"px", 1.0}}, true}};
  const auto m = match_columns(table, specs, problems);
  problems.throw_if_any();
  std::vector<SpotRegion> regions;
  std::map<std::string, int> seen;
  for (const CsvRow& row : table.rows) {
    const auto spot = cell_label(table, row, m[0], problems);
    int v[4] = {0, 0, 0, 0};
    bool ok = spot.has_value();
    for (int k = 0; k < 4; ++k) {
      const auto n = cell_number(table, row, m[k + 1], problems);
      if (!n) {
        ok = false;
        continue;
      }
      const double least = k < 2 ? 0.0 : 1.0;
      if (*n != std::floor(*n) || *n < least || *n > 1e6) {
        problems.add(table.at(row.line) + "column '" + table.header[m[k + 1].index] +
                     "': " + row.cells[m[k + 1].index] +
                     " must be a whole number of pixels >= " + format(least));
        ok = false;
        continue;
      }
      v[k] = static_cast<int>(*n);
    }
    if (!ok) continue;
    if (auto [it, fresh] = seen.try_emplace(*spot, row.line); !fresh) {
      problems.add(table.at(row.line) + "spot '" + *spot + "' already has a region at line " +
                   std::to_string(it->second));
      continue;
    }
    regions.push_back({*spot, v[0], v[1], v[2], v[3], row.line});
  }
  problems.throw_if_any();
  return regions;
}

std::vector<std::pair<std::string, std::vector<IrradianceStep>>> parse_exposure_log(
    const CsvTable& table, const std::vector<SpotRegion>& regions, const PointSourceLed* led) {
  ProblemList problems;
  const std::vector<ColumnSpec> specs = {time_spec(), spot_spec(), irradiance_spec(), pwm_spec(),
                                         distance_spec()};
  const auto m = match_columns(table, specs, problems);
  problems.throw_if_any();
  const IrradianceColumns irradiance(table, m, 2, led, problems);
  problems.throw_if_any();
  std::vector<std::pair<std::string, std::vector<IrradianceStep>>> out;
  for (const auto& r : regions) out.emplace_back(r.spot, std::vector<IrradianceStep>{});
  TimeOrder order;
  for (const CsvRow& row : table.rows) {
    const auto time = cell_number(table, row, m[0], problems);
    const auto spot = cell_label(table, row, m[1], problems);
    const auto e = irradiance.read(table, row, problems);
    if (!time || !spot || !e) continue;
    const auto it =
        std::find_if(out.begin(), out.end(), [&](const auto& p) { return p.first == *spot; });
    if (it == out.end()) {
      problems.add(table.at(row.line) + "spot '" + *spot + "' has no region in the regions file");
      continue;
    }
    order.check(table, "spot", *spot, *time, row.line, problems);
    it->second.push_back({*time, *e});
  }
  problems.throw_if_any();
  return out;
}

FloorData load_floor_video(const std::filesystem::path& video,
                           const std::filesystem::path& regions_file,
                           const std::filesystem::path& exposure_log, const VideoOptions& options,
                           const PointSourceLed* led) {
  const CsvTable regions_table = read_csv(regions_file);
  const auto regions = parse_regions(regions_table);
  const CsvTable log_table = read_csv(exposure_log);
  const auto schedules = parse_exposure_log(log_table, regions, led);

  cv::VideoCapture capture(video.string());
  if (!capture.isOpened()) {
    throw core::UsageError(video.string() + ": cannot open video (no OpenCV reader for it)");
  }
  const double fps = options.fps > 0 ? options.fps : capture.get(cv::CAP_PROP_FPS);
  if (!(fps > 0) || !std::isfinite(fps)) {
    throw core::ModelError(video.string() +
                           ": the video records no frame rate; give it (video fps option)");
  }

  FloorData data;
  data.observable = options.linear ? FloorObservable::kLinear8 : FloorObservable::kSrgb8;
  data.channels = {true, true, true};
  for (std::size_t k = 0; k < regions.size(); ++k) {
    data.spots.push_back({regions[k].spot, {}, schedules[k].second});
  }
  cv::Mat frame, bgr;
  int index = 0;
  while (capture.read(frame)) {
    if (frame.empty()) break;
    if (frame.channels() == 1) {
      cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
    } else if (frame.channels() == 4) {
      cv::cvtColor(frame, bgr, cv::COLOR_BGRA2BGR);
    } else {
      bgr = frame;
    }
    if (bgr.depth() != CV_8U) {
      throw core::ModelError(video.string() + ": frame " + std::to_string(index) +
                             " is not 8-bit per channel");
    }
    if (index == 0) {
      ProblemList problems;
      for (const auto& r : regions) {
        if (r.x + r.width > bgr.cols || r.y + r.height > bgr.rows) {
          problems.add(regions_table.at(r.line) + "region of spot '" + r.spot +
                       "' extends outside the " + std::to_string(bgr.cols) + " x " +
                       std::to_string(bgr.rows) + " frame");
        }
      }
      problems.throw_if_any();
    }
    const double t = options.start_time + index / fps;
    for (std::size_t k = 0; k < regions.size(); ++k) {
      const auto& r = regions[k];
      const cv::Scalar mean = cv::mean(bgr(cv::Rect(r.x, r.y, r.width, r.height)));
      FloorSample s;
      s.time = t;
      s.line = index;
      s.value = {mean[2], mean[1], mean[0]};  // OpenCV frames are BGR
      s.observed = {true, true, true};
      data.spots[k].samples.push_back(s);
    }
    ++index;
  }
  if (index == 0) throw core::ModelError(video.string() + ": the video has no frames");

  std::uint64_t h = hash_file(video, kFnvBasis);
  const std::uint64_t video_hash = h;
  h = core::fnv1a64(std::to_string(regions_table.content_hash), h);
  h = core::fnv1a64(std::to_string(log_table.content_hash), h);
  data.hash = h;
  data.description = "floor video " + video.string() + " (" + std::to_string(index) +
                     " frames at " + format(fps) + " fps) with regions " + regions_file.string() +
                     " and exposure log " + exposure_log.string();
  data.sources = {video.string() + " (FNV-1a " + hex(video_hash) + ")",
                  regions_table.file + " (FNV-1a " + hex(regions_table.content_hash) + ")",
                  log_table.file + " (FNV-1a " + hex(log_table.content_hash) + ")"};
  drop_clipped(data);
  return data;
}

}  // namespace habanero::calibration
