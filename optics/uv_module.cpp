#include "core/format.h"
#include "optics/uv_module.h"

#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>

namespace habanero::optics {

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// Half-intensity half-angles, degrees: 0 would be a laser (m → ∞; a denormal also underflows to
// 0 radians) and 90 an emitter whose intensity never halves (m → 0). LEDs beam between a few
// degrees and about 70.
core::Range half_angle_range() { return core::Range::between(0.1, 89).usual(5, 75); }
// The cache key packs tilt bins of ±π into 24 bits each; 0.01° bins are far finer than any tilt
// that changes the footprint, 10° far coarser than a useful one.
core::Range tilt_step_range() { return core::Range::between(0.01, 10.0); }
core::Range cutoff_range() { return {0.0, 1.0, true, true}; }
// Radiant power of one LED, W: 0 (off) to 1 W (a high-power UV LED; the ring's 5 mm LEDs give
// a few mW).
// LEDs sit on the robot: within 0.2 m of its centre horizontally (the e-puck is 0.035 m in
// radius; usually within 0.06 m) and below 0.2 m above the floor (usually 2-50 mm).
core::Range led_xy_range() { return core::Range::between(-0.2, 0.2).usual(-0.06, 0.06); }
core::Range led_z_range() { return core::Range{0.0, 0.2, true, false}.usual(0.002, 0.05); }
// Footprints are cut at a radius of at most 0.5 m (a spot a few centimetres across usually).
core::Range max_radius_range() { return core::Range{0.0, 0.5, true, false}.usual(0.005, 0.2); }
core::Range power_range() { return core::Range::between(0.0, 1.0).usual(0.0005, 0.05); }
constexpr int kMaxSupersampling = 32;
constexpr int kMaxCacheSize = 1000000;

std::vector<std::string_view> split(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\n')) ++i;
    std::size_t j = i;
    while (j < text.size() && text[j] != ' ' && text[j] != '\t' && text[j] != '\n') ++j;
    if (j > i) tokens.push_back(text.substr(i, j - i));
    i = j;
  }
  return tokens;
}

// Reads `axis="x y z"` of `node`: nullopt (and a recorded problem) if it is not three numbers
// of a direction below the horizon.
std::optional<Eigen::Vector3d> read_axis(const core::ModelNode& node) {
  const std::string text = node.text("axis");
  const auto tokens = split(text);
  Eigen::Vector3d v;
  bool numbers = tokens.size() == 3;
  for (std::size_t k = 0; numbers && k < 3; ++k) {
    const auto parsed = core::parse_number(tokens[k]);
    numbers = parsed.has_value();
    if (numbers) v[static_cast<Eigen::Index>(k)] = *parsed;
  }
  if (!numbers) {
    node.attribute_error("axis", "must be three numbers 'x y z'");
    return std::nullopt;
  }
  const double length = v.norm();
  // A down-facing LED: an axis at or above the horizon would light the floor only at grazing
  // incidence, which the module cannot do and the footprint's extent bound does not cover.
  if (!(length > 0.0) || !(v.z() / length < -1e-9)) {
    node.attribute_error("axis", "must point below the horizon (z < 0)");
    return std::nullopt;
  }
  return v / length;
}

// Reads a mode's LED list `leds="1 2 3"`: ids that exist, each once, at least one.
std::vector<int> read_mode(const core::ModelNode& node, const UvModuleModel& model) {
  std::vector<int> ids;
  if (!node.valid()) return ids;
  const std::string text = node.text("leds");
  if (!node.has("leds")) return ids;
  for (std::string_view token : split(text)) {
    const auto parsed = core::parse_number(token);
    if (!parsed || *parsed != std::floor(*parsed)) {
      node.attribute_error("leds", "'" + std::string(token) + "' is not an LED id");
      continue;
    }
    const int id = static_cast<int>(*parsed);
    if (model.led(id) == nullptr) {
      node.attribute_error("leds", "LED " + std::to_string(id) + " is not defined in <leds>");
      continue;
    }
    bool repeated = false;
    for (int other : ids) repeated = repeated || other == id;
    if (repeated) {
      node.attribute_error("leds", "LED " + std::to_string(id) + " is listed twice");
      continue;
    }
    ids.push_back(id);
  }
  if (ids.empty()) node.attribute_error("leds", "must list at least one LED");
  return ids;
}

}  // namespace

double lambertian_order(double half_angle) {
  return -std::log(2.0) / std::log(std::cos(half_angle));
}

double on_axis_intensity(double power, double order) {
  return (order + 1.0) * power / (2.0 * std::numbers::pi);
}

double radiant_intensity(double on_axis, double order, double cos_theta) {
  if (!(cos_theta > 0.0)) return 0.0;
  return on_axis * std::pow(cos_theta, order);
}

double floor_irradiance(const Eigen::Vector3d& source, const Eigen::Vector3d& axis, double on_axis,
                        double order, const Eigen::Vector2d& point) {
  if (!(source.z() > 0.0)) return 0.0;
  const Eigen::Vector3d v(point.x() - source.x(), point.y() - source.y(), -source.z());
  const double r2 = v.squaredNorm();
  const double r = std::sqrt(r2);
  const double cos_theta = axis.dot(v) / r;
  // The floor's normal is +z, so the cosine of incidence is the source's height over r.
  const double cos_psi = source.z() / r;
  return radiant_intensity(on_axis, order, cos_theta) * cos_psi / r2;
}

double UvLed::lambertian_order() const { return optics::lambertian_order(half_angle); }

const UvLed* UvModuleModel::led(int id) const {
  for (const UvLed& l : leds) {
    if (l.id == id) return &l;
  }
  return nullptr;
}

double UvModuleModel::radiant_power(const UvLed& l) const {
  return l.power * static_cast<double>(pwm) / kUvPwmFullScale;
}

std::vector<std::string> UvModuleModel::validate() const {
  std::vector<std::string> problems;
  auto check = [&](const std::string& field, double value, const core::Range& range) {
    if (!range.contains(value)) {
      problems.push_back(field + " = " + core::format_number(value) + ": " + range.describe());
    }
  };
  check("pwm", pwm, core::Range::between(0, kUvPwmFullScale));
  if (leds.empty()) problems.push_back("leds: must contain at least one LED");
  for (std::size_t k = 0; k < leds.size(); ++k) {
    const UvLed& l = leds[k];
    const std::string at = "leds[" + std::to_string(k) + "].";
    for (std::size_t q = 0; q < k; ++q) {
      if (leds[q].id == l.id)
        problems.push_back(at + "id = " + std::to_string(l.id) + ": repeated");
    }
    check(at + "position.x", l.position.x(), led_xy_range());
    check(at + "position.y", l.position.y(), led_xy_range());
    check(at + "position.z", l.position.z(), led_z_range());
    check(at + "half_angle (degrees)", l.half_angle / kDegree, half_angle_range());
    check(at + "power", l.power, power_range());
    if (!(std::abs(l.axis.norm() - 1.0) < 1e-9) || !(l.axis.z() < -1e-9)) {
      problems.push_back(at + "axis: must be a unit vector pointing below the horizon");
    }
  }
  auto check_mode = [&](const char* mode, const std::vector<int>& ids) {
    if (ids.empty()) problems.push_back(std::string(mode) + ": must list at least one LED");
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (led(ids[k]) == nullptr) {
        problems.push_back(std::string(mode) + ": LED " + std::to_string(ids[k]) +
                           " is not defined");
      }
      for (std::size_t q = 0; q < k; ++q) {
        if (ids[q] == ids[k]) {
          problems.push_back(std::string(mode) + ": LED " + std::to_string(ids[k]) +
                             " is listed twice");
        }
      }
    }
  };
  check_mode("thin", thin);
  check_mode("thick", thick);
  check("supersampling", supersampling, core::Range::between(1, kMaxSupersampling));
  check("relative_cutoff", relative_cutoff, cutoff_range());
  check("tilt_step (degrees)", tilt_step / kDegree, tilt_step_range());
  check("max_radius", max_radius, max_radius_range());
  check("cache_size", cache_size, core::Range::between(1, kMaxCacheSize));
  return problems;
}

UvModuleModel load_uv_module_model(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("uv_module");
  UvModuleModel m;
  m.name = root.text("name", "");

  m.pwm = root.child("driver").integer("pwm", 0, kUvPwmFullScale);

  // <leds> may give any per-LED attribute but x, y and id once for all its <led> children.
  auto leds = root.child("leds");
  std::optional<double> default_z;
  std::optional<double> default_half_angle;
  std::optional<double> default_power;
  std::optional<Eigen::Vector3d> default_axis;
  if (leds.valid()) {
    if (leds.has("z")) default_z = leds.number("z", led_z_range());
    if (leds.has("half_angle")) default_half_angle = leds.number("half_angle", half_angle_range());
    if (leds.has("power")) default_power = leds.number("power", power_range());
    if (leds.has("axis")) default_axis = read_axis(leds);
  }
  auto value = [](const core::ModelNode& led, const char* attribute, const Range& range,
                  const std::optional<double>& fallback) {
    if (!led.has(attribute) && fallback) return *fallback;
    return led.number(attribute, range);
  };
  for (const auto& node : leds.children("led")) {
    UvLed l;
    l.origin = document.file() + ":" + std::to_string(node.line());
    l.id = node.integer("id", 1, 99);
    if (const UvLed* first = m.led(l.id); first != nullptr && node.has("id")) {
      node.attribute_error("id", "repeats the id of the LED at " + first->origin);
    }
    l.position.x() = node.number("x", led_xy_range());
    l.position.y() = node.number("y", led_xy_range());
    l.position.z() = value(node, "z", led_z_range(), default_z);
    l.half_angle = value(node, "half_angle", half_angle_range(), default_half_angle) * kDegree;
    l.power = value(node, "power", power_range(), default_power);
    if (node.has("axis")) {
      l.axis = read_axis(node).value_or(l.axis);
    } else if (default_axis) {
      l.axis = *default_axis;
    }
    m.leds.push_back(std::move(l));
  }
  if (leds.valid() && m.leds.empty()) leds.error("<leds> must contain at least one <led>");

  m.thin = read_mode(root.child("thin"), m);
  m.thick = read_mode(root.child("thick"), m);

  auto footprint = root.child("footprint");
  m.supersampling = footprint.integer("supersampling", 1, kMaxSupersampling);
  m.relative_cutoff = footprint.number("relative_cutoff", cutoff_range());
  m.tilt_step = footprint.number("tilt_step", tilt_step_range()) * kDegree;
  m.max_radius = footprint.number("max_radius", max_radius_range());
  m.cache_size = footprint.integer("cache_size", 1, kMaxCacheSize);

  reader.finish();
  return m;
}

}  // namespace habanero::optics
