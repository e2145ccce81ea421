#include "core/format.h"
#include "optics/uv_footprint.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/error.h"

namespace habanero::optics {

namespace {

// Rigid motion from the robot frame to the heading frame for a tilt: a rotation about a pivot
// that stays on the floor.
struct Tilt {
  Eigen::Matrix3d rotation;  // robot → heading
  Eigen::Vector3d pivot;     // the same point in both frames

  Eigen::Vector3d to_heading(const Eigen::Vector3d& q) const {
    return rotation * (q - pivot) + pivot;
  }
  Eigen::Vector3d to_robot(const Eigen::Vector3d& p) const {
    return rotation.transpose() * (p - pivot) + pivot;
  }
};

Tilt make_tilt(double pitch, double roll, double wheel_separation) {
  Tilt t;
  t.rotation = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  // Positive roll raises the left wheel: the robot rests on the right one, and vice versa. At
  // roll 0 both pivots give the same motion (a pure pitch leaves the y axis in place).
  const double side = roll > 0.0 ? -1.0 : (roll < 0.0 ? 1.0 : 0.0);
  t.pivot = Eigen::Vector3d(0.0, side * 0.5 * wheel_separation, 0.0);
  return t;
}

// One lit LED placed for a tilt.
struct Source {
  Eigen::Vector3d robot_position;  // robot frame, m (occlusion is tested in the robot frame)
  Eigen::Vector3d position;        // heading frame, m
  Eigen::Vector3d axis;            // heading frame, unit
  double on_axis = 0.0;            // I₀, W/sr
  double order = 0.0;              // m
  double reach = 0.0;              // no floor point farther from the foot gets its share, m
};

// Narrows [t0, t1] to the parameters where a + t d lies in [lo, hi]; false if nothing is left.
bool clip_slab(double a, double d, double lo, double hi, double& t0, double& t1) {
  if (d == 0.0) return a > lo && a < hi;
  double ta = (lo - a) / d;
  double tb = (hi - a) / d;
  if (ta > tb) std::swap(ta, tb);
  t0 = std::max(t0, ta);
  t1 = std::min(t1, tb);
  return t0 < t1;
}

// Narrows [t0, t1] to the parameters where (a + t d) lies inside the circle of `radius` about
// the origin (2-D); false if nothing is left.
bool clip_circle(double ax, double ay, double dx, double dy, double radius, double& t0,
                 double& t1) {
  const double a = dx * dx + dy * dy;
  const double b = ax * dx + ay * dy;
  const double c = ax * ax + ay * ay - radius * radius;
  if (a == 0.0) return c < 0.0;
  const double discriminant = b * b - a * c;
  if (!(discriminant > 0.0)) return false;
  const double s = std::sqrt(discriminant);
  t0 = std::max(t0, (-b - s) / a);
  t1 = std::min(t1, (-b + s) / a);
  return t0 < t1;
}

// True if the open segment from `a` to `a + d` (robot frame) passes through the robot. Grazing
// contact (a segment of zero length inside) does not shade.
bool shaded(const RobotOccluder& r, const Eigen::Vector3d& a, const Eigen::Vector3d& d) {
  {
    double t0 = 0.0;
    double t1 = 1.0;
    if (clip_slab(a.z(), d.z(), r.body_bottom, r.body_top, t0, t1) &&
        clip_circle(a.x(), a.y(), d.x(), d.y(), r.body_radius, t0, t1)) {
      return true;
    }
  }
  for (double side : {-1.0, 1.0}) {
    const double centre_y = side * 0.5 * r.wheel_separation;
    if (r.wheel_width > 0.0) {
      double t0 = 0.0;
      double t1 = 1.0;
      if (clip_slab(a.y(), d.y(), centre_y - 0.5 * r.wheel_width, centre_y + 0.5 * r.wheel_width,
                    t0, t1) &&
          clip_circle(a.x(), a.z() - r.wheel_radius, d.x(), d.z(), r.wheel_radius, t0, t1)) {
        return true;
      }
    } else if (d.y() != 0.0) {
      const double t = (centre_y - a.y()) / d.y();
      if (t > 0.0 && t < 1.0) {
        const double x = a.x() + t * d.x();
        const double z = a.z() + t * d.z() - r.wheel_radius;
        if (x * x + z * z < r.wheel_radius * r.wheel_radius) return true;
      }
    }
  }
  return false;
}

// Inside the body or a wheel (open volumes).
const char* inside_robot(const RobotOccluder& r, const Eigen::Vector3d& p) {
  if (p.x() * p.x() + p.y() * p.y() < r.body_radius * r.body_radius && p.z() > r.body_bottom &&
      p.z() < r.body_top) {
    return "body";
  }
  for (double side : {-1.0, 1.0}) {
    const double dy = p.y() - side * 0.5 * r.wheel_separation;
    const double dz = p.z() - r.wheel_radius;
    if (std::abs(dy) < 0.5 * r.wheel_width &&
        p.x() * p.x() + dz * dz < r.wheel_radius * r.wheel_radius) {
      return "wheel";
    }
  }
  return nullptr;
}

// Farthest distance from an LED's foot point at which its irradiance can still reach
// `threshold` (W/m^2). With γ the angle from the vertical below the LED at height h, and δ the
// axis's angle from the vertical, the angle θ off the axis is at least γ − δ, so
//     E = I₀ cos^m θ cos γ / r² <= (I₀ / h²) cos^m(max(0, γ − δ)) cos³ γ,
// which falls monotonically in γ; the reach is h tan γ* where the bound meets the threshold.
double reach_of(const Source& s, double threshold, double max_radius) {
  const double h = s.position.z();
  const double q = threshold * h * h / s.on_axis;
  if (!(q < 1.0)) return 0.0;
  const double delta = std::acos(std::clamp(-s.axis.z(), -1.0, 1.0));
  auto bound = [&](double gamma) {
    const double c = std::cos(std::max(0.0, gamma - delta));
    const double v = std::cos(gamma);
    return std::pow(c, s.order) * v * v * v;
  };
  double lo = 0.0;
  double hi = 0.5 * std::numbers::pi;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (bound(mid) >= q ? lo : hi) = mid;
  }
  return std::min(h * std::tan(hi), max_radius);
}

std::uint64_t cache_key(UvMode mode, long pitch_bin, long roll_bin) {
  constexpr long kOffset = 1L << 23;
  return (static_cast<std::uint64_t>(pitch_bin + kOffset) << 26) |
         (static_cast<std::uint64_t>(roll_bin + kOffset) << 2) | static_cast<std::uint64_t>(mode);
}

}  // namespace

double UvKernel::irradiance_at(int i, int j) const {
  const int a = i - first_column_;
  const int b = j - first_row_;
  if (a < 0 || b < 0 || a >= columns_ || b >= rows_) return 0.0;
  return dense_[static_cast<std::size_t>(b) * columns_ + a];
}

UvFootprint::UvFootprint(UvModuleModel model, const RobotOccluder& robot, double cell_size)
    : model_(std::move(model)), robot_(robot), cell_size_(cell_size) {
  const auto problems = model_.validate();
  if (!problems.empty()) {
    std::string message = "UV footprint: invalid UV module model";
    for (const auto& p : problems) message += "\n  " + p;
    throw std::invalid_argument(message);
  }
  if (!(cell_size > 0.0) || !std::isfinite(cell_size)) {
    throw std::invalid_argument("UV footprint: cell size " + core::format_number(cell_size) +
                                ": must be a finite number > 0");
  }
  const RobotOccluder& r = robot_;
  const bool finite = std::isfinite(r.body_radius) && std::isfinite(r.body_bottom) &&
                      std::isfinite(r.body_top) && std::isfinite(r.wheel_radius) &&
                      std::isfinite(r.wheel_separation) && std::isfinite(r.wheel_width);
  if (!finite || !(r.wheel_separation >= 0.0) ||
      (r.enabled && !(r.body_radius > 0.0 && r.body_bottom >= 0.0 && r.body_top > r.body_bottom &&
                      r.wheel_radius > 0.0 && r.wheel_width >= 0.0))) {
    throw std::invalid_argument(
        "UV footprint: robot occluder body radius " + core::format_number(r.body_radius) + ", bottom " +
        core::format_number(r.body_bottom) + ", top " + core::format_number(r.body_top) + ", wheel radius " +
        core::format_number(r.wheel_radius) + ", separation " + core::format_number(r.wheel_separation) + ", width " +
        core::format_number(r.wheel_width) +
        ": needs radius > 0, 0 <= bottom < top, wheel radius > 0, separation >= 0, width >= 0");
  }
  if (r.enabled) {
    for (const UvLed& led : model_.leds) {
      if (const char* part = inside_robot(r, led.position)) {
        throw core::ModelError(led.origin + ": LED " + std::to_string(led.id) + " at (" +
                               core::format_number(led.position.x()) + ", " + core::format_number(led.position.y()) + ", " +
                               core::format_number(led.position.z()) + ") is inside the robot's " + part +
                               ": its light could never leave the robot");
      }
    }
  }
  for (UvMode mode : {UvMode::kNone, UvMode::kThin, UvMode::kThick}) {
    level_[static_cast<int>(mode)] = std::make_shared<const UvKernel>(trace(mode, 0.0, 0.0));
  }
}

// The LED ids of a lit mode (kOff lights none and is never traced).
const std::vector<int>& UvFootprint::lit(UvMode mode) const {
  return mode == UvMode::kThick ? model_.thick : model_.thin;
}

std::shared_ptr<const UvKernel> UvFootprint::kernel(UvMode mode, double pitch, double roll) {
  const double limit = std::numbers::pi * (1.0 + 1e-12);
  if (!(std::abs(pitch) <= limit) || !(std::abs(roll) <= limit)) {
    throw std::invalid_argument("UV footprint: tilt pitch " + core::format_number(pitch) + ", roll " +
                                core::format_number(roll) + " rad: must be finite and within [-pi, pi]");
  }
  const long pitch_bin = std::lround(pitch / model_.tilt_step);
  const long roll_bin = std::lround(roll / model_.tilt_step);
  if (mode == UvMode::kNone || (pitch_bin == 0 && roll_bin == 0)) {
    return level_[static_cast<int>(mode)];
  }
  ++clock_;
  const std::uint64_t key = cache_key(mode, pitch_bin, roll_bin);
  if (auto it = cache_.find(key); it != cache_.end()) {
    it->second.last_use = clock_;
    return it->second.kernel;
  }
  if (cache_.size() >= static_cast<std::size_t>(model_.cache_size)) {
    // Least recently used out; a caller still holding it keeps its copy alive.
    auto oldest = cache_.begin();
    for (auto it = cache_.begin(); it != cache_.end(); ++it) {
      if (it->second.last_use < oldest->second.last_use) oldest = it;
    }
    cache_.erase(oldest);
  }
  auto traced = std::make_shared<const UvKernel>(
      trace(mode, static_cast<double>(pitch_bin) * model_.tilt_step,
            static_cast<double>(roll_bin) * model_.tilt_step));
  ++traces_;
  cache_.emplace(key, Entry{traced, clock_});
  return traced;
}

UvKernel UvFootprint::trace(UvMode mode, double pitch, double roll) const {
  UvKernel k;
  k.mode_ = mode;
  k.pitch_ = pitch;
  k.roll_ = roll;
  k.cell_size_ = cell_size_;
  if (mode == UvMode::kNone) return k;

  const Tilt tilt = make_tilt(pitch, roll, robot_.wheel_separation);
  std::vector<Source> sources;
  // The cutoff is relative to the brightest lit LED's peak on the level robot (I₀ / h², straight
  // below a down-facing LED), so it does not move with the tilt.
  double reference = 0.0;
  for (int id : lit(mode)) {
    const UvLed& led = *model_.led(id);
    Source s;
    s.order = led.lambertian_order();
    s.on_axis = on_axis_intensity(model_.radiant_power(led), s.order);
    if (!(s.on_axis > 0.0)) continue;
    reference = std::max(reference, s.on_axis / (led.position.z() * led.position.z()));
    s.robot_position = led.position;
    s.position = tilt.to_heading(led.position);
    s.axis = tilt.rotation * led.axis;
    // Tilted past the floor: the LED shines into it or from below it.
    if (!(s.position.z() > 0.0)) continue;
    sources.push_back(s);
  }
  const double threshold = model_.relative_cutoff * reference;
  k.cutoff_ = threshold;
  if (sources.empty()) return k;

  // A cell reaches the threshold only where some LED gives at least threshold / n, so the
  // discs of that reach about the LEDs' feet hold every cell that can be kept.
  const double share = threshold / static_cast<double>(sources.size());
  double lo_x = std::numeric_limits<double>::infinity();
  double lo_y = lo_x;
  double hi_x = -lo_x;
  double hi_y = -lo_x;
  for (Source& s : sources) {
    s.reach = reach_of(s, share, model_.max_radius);
    lo_x = std::min(lo_x, s.position.x() - s.reach);
    hi_x = std::max(hi_x, s.position.x() + s.reach);
    lo_y = std::min(lo_y, s.position.y() - s.reach);
    hi_y = std::max(hi_y, s.position.y() + s.reach);
  }
  const double c = cell_size_;
  const int i0 = static_cast<int>(std::floor(lo_x / c));
  const int i1 = static_cast<int>(std::floor(hi_x / c));
  const int j0 = static_cast<int>(std::floor(lo_y / c));
  const int j1 = static_cast<int>(std::floor(hi_y / c));

  const int n_sub = model_.supersampling;
  const double sub = 1.0 / n_sub;
  std::vector<double> dense(static_cast<std::size_t>(i1 - i0 + 1) * (j1 - j0 + 1), 0.0);
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const double x0 = i * c;
      const double y0 = j * c;
      bool candidate = false;
      for (const Source& s : sources) {
        // Distance from the foot to the nearest point of the cell.
        const double dx = std::max({x0 - s.position.x(), 0.0, s.position.x() - (x0 + c)});
        const double dy = std::max({y0 - s.position.y(), 0.0, s.position.y() - (y0 + c)});
        candidate = candidate || dx * dx + dy * dy <= s.reach * s.reach;
      }
      if (!candidate) continue;
      double sum = 0.0;
      for (int b = 0; b < n_sub; ++b) {
        for (int a = 0; a < n_sub; ++a) {
          const Eigen::Vector2d p(x0 + (a + 0.5) * sub * c, y0 + (b + 0.5) * sub * c);
          const Eigen::Vector3d p_robot = tilt.to_robot(Eigen::Vector3d(p.x(), p.y(), 0.0));
          for (const Source& s : sources) {
            const double e = floor_irradiance(s.position, s.axis, s.on_axis, s.order, p);
            if (e > 0.0 && robot_.enabled &&
                shaded(robot_, s.robot_position, p_robot - s.robot_position)) {
              continue;
            }
            sum += e;
          }
        }
      }
      const double mean = sum * sub * sub;
      if (mean >= threshold && mean > 0.0) {
        dense[static_cast<std::size_t>(j - j0) * (i1 - i0 + 1) + (i - i0)] = mean;
      }
    }
  }

  // Keep the cells above the cutoff, row by row (the order the sweep's scratch grid is laid
  // out in), even columns of a row before its odd ones: the sweep adds each cell to a 2 × 2
  // block of floor cells, and blocks two columns apart do not overlap, so successive additions
  // never wait for the previous one's store. Plus a dense copy over their index box.
  int ki0 = i1 + 1, ki1 = i0 - 1, kj0 = j1 + 1, kj1 = j0 - 1;
  k.min_cx_ = k.min_cy_ = std::numeric_limits<double>::infinity();
  k.max_cx_ = k.max_cy_ = -std::numeric_limits<double>::infinity();
  for (int j = j0; j <= j1; ++j) {
    for (int q = 0; q <= i1 - i0; ++q) {
      const int half = (i1 - i0 + 2) / 2;
      const int i = i0 + (q < half ? 2 * q : 2 * (q - half) + 1);
      const double e = dense[static_cast<std::size_t>(j - j0) * (i1 - i0 + 1) + (i - i0)];
      if (e == 0.0) continue;
      const double cx = i + 0.5;
      const double cy = j + 0.5;
      k.column_.push_back(i);
      k.row_.push_back(j);
      k.e_.push_back(e);
      k.centre_x_.push_back(cx);
      k.centre_y_.push_back(cy);
      k.centre_x_f_.push_back(static_cast<float>(cx));
      k.centre_y_f_.push_back(static_cast<float>(cy));
      k.e_f_.push_back(static_cast<float>(e));
      k.peak_ = std::max(k.peak_, e);
      k.floor_power_ += e * c * c;
      k.reach_ = std::max(k.reach_, std::hypot(cx, cy) * c);
      k.min_cx_ = std::min(k.min_cx_, cx);
      k.max_cx_ = std::max(k.max_cx_, cx);
      k.min_cy_ = std::min(k.min_cy_, cy);
      k.max_cy_ = std::max(k.max_cy_, cy);
      ki0 = std::min(ki0, i);
      ki1 = std::max(ki1, i);
      kj0 = std::min(kj0, j);
      kj1 = std::max(kj1, j);
    }
  }
  if (k.e_.empty()) {
    k.min_cx_ = k.max_cx_ = k.min_cy_ = k.max_cy_ = 0.0;
    return k;
  }
  k.first_column_ = ki0;
  k.first_row_ = kj0;
  k.columns_ = ki1 - ki0 + 1;
  k.rows_ = kj1 - kj0 + 1;
  while (k.e_f_.size() % UvKernel::kSimdBlock != 0) {
    k.centre_x_f_.push_back(k.centre_x_f_.front());
    k.centre_y_f_.push_back(k.centre_y_f_.front());
    k.e_f_.push_back(0.0f);
  }
  k.dense_.assign(static_cast<std::size_t>(k.columns_) * k.rows_, 0.0);
  for (std::size_t q = 0; q < k.e_.size(); ++q) {
    k.dense_[static_cast<std::size_t>(k.row_[q] - kj0) * k.columns_ + (k.column_[q] - ki0)] =
        k.e_[q];
  }
  return k;
}

}  // namespace habanero::optics
