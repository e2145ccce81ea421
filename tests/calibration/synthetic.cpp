#include "synthetic.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "calibration/fit_photochromic.h"
#include "photochromic/field.h"

namespace habanero::calibration::testing {

namespace {

double log_uniform(core::RandomStream& rng, double lo, double hi) {
  return std::exp(rng.uniform(std::log(lo), std::log(hi)));
}

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  return buffer;
}

}  // namespace

SyntheticFloorOptions default_floor_options() {
  SyntheticFloorOptions o;
  o.spots = {
      {{10.0, 40.0, 0.5}, {150.0, 40.0, 0.5}},                      // weak: k_uv ~ k_th
      {{10.0, 5.0, 5.0}, {120.0, 2.0, 5.0}, {200.0, 10.0, 5.0}},    // medium
      {{10.0, 1.0, 50.0}, {100.0, 0.5, 50.0}, {200.0, 3.0, 50.0}},  // strong: saturates
  };
  return o;
}

std::map<std::string, double> truth_of(const photochromic::PhotochromicMaterial& m) {
  std::map<std::string, double> t = {{"colouring.per_irradiance", m.colouring_per_irradiance},
                                     {"fading.fast_share", m.fast_share},
                                     {"fading.fast_rate", m.fast_fading_rate},
                                     {"fading.slow_rate", m.slow_fading_rate},
                                     {"fatigue.per_conversion", m.fatigue_per_conversion}};
  const char* c[] = {"r", "g", "b"};
  for (int k = 0; k < 3; ++k) {
    t[std::string("appearance.white.") + c[k]] = m.white_reflectance[k];
    t[std::string("appearance.density.") + c[k]] = m.coloured_density[k];
  }
  return t;
}

photochromic::PhotochromicMaterial random_material(core::RandomStream& rng) {
  photochromic::PhotochromicMaterial m;
  m.name = "truth";
  m.colouring_per_irradiance = log_uniform(rng, 0.1, 1.0);
  m.fast_share = rng.uniform(0.35, 0.75);
  m.fast_fading_rate = log_uniform(rng, 0.1, 0.4);
  m.slow_fading_rate = log_uniform(rng, 0.01, 0.04);
  m.white_reflectance = {rng.uniform(0.7, 0.92), rng.uniform(0.7, 0.92), rng.uniform(0.7, 0.92)};
  m.coloured_density = {rng.uniform(0.05, 0.15), rng.uniform(0.3, 0.7), rng.uniform(0.08, 0.2)};
  m.detection_green_drop = 0.1;
  return m;
}

FloorData synthetic_floor(const photochromic::PhotochromicMaterial& truth,
                          const SyntheticFloorOptions& options, core::RandomStream& rng) {
  const int n_spots = static_cast<int>(options.spots.size());
  photochromic::PhotochromicField field(truth, 0.0, 0.1 * n_spots, 0.0, 0.1, 0.1);
  FloorData data;
  data.description = "synthetic floor data";
  data.observable = options.observable;
  data.channels = {true, true, true};
  const bool counts = options.observable == FloorObservable::kLinear8 ||
                      options.observable == FloorObservable::kSrgb8;
  const auto samples = static_cast<int>(std::floor(options.duration / options.sample_period));
  for (int s = 0; s < n_spots; ++s) {
    const photochromic::CellIndex cell{s, 0};
    auto pulses = options.spots[s];
    std::sort(pulses.begin(), pulses.end(),
              [](const Pulse& a, const Pulse& b) { return a.start < b.start; });
    FloorSpot spot;
    spot.name = "spot" + std::to_string(s + 1);
    for (const Pulse& p : pulses) {
      spot.schedule.push_back({p.start, p.irradiance});
      spot.schedule.push_back({p.start + p.duration, 0.0});
    }
    for (int i = 0; i <= samples; ++i) {
      const double t = i * options.sample_period;
      const double x = field.coloured_fraction(cell, t);
      FloorSample sample;
      sample.time = t;
      sample.line = i;
      for (int c = 0; c < kChannels; ++c) {
        double v = predict_observation(options.observable, truth.white_reflectance[c],
                                       truth.coloured_density[c], x);
        v += options.noise_sigma * rng.gaussian();
        if (rng.bernoulli(options.outlier_fraction)) {
          // Gross errors (a glint, a shadow, a robot crossing the spot): 20-60 sigma off.
          v += (rng.bernoulli(0.5) ? 1.0 : -1.0) * rng.uniform(20.0, 60.0) * options.noise_sigma;
        }
        if (counts) v = std::clamp(v, 0.5, 254.5);
        sample.value[c] = v;
        sample.observed[c] = true;
      }
      spot.samples.push_back(sample);
      // Expose until the next sample, split at pulse edges.
      const double t1 = (i + 1) * options.sample_period;
      for (const Pulse& p : pulses) {
        const double a = std::max(t, p.start);
        const double b = std::min(t1, p.start + p.duration);
        if (b > a) field.expose(cell, p.irradiance, a, b);
      }
    }
    data.spots.push_back(std::move(spot));
  }
  return data;
}

std::string floor_table_csv(const FloorData& data) {
  // Sample rows carry the irradiance in force from the sample on; schedule changes between
  // samples get rows of their own with empty colour cells.
  std::ostringstream out;
  const char* suffix = data.observable == FloorObservable::kLinear8       ? "_linear"
                       : data.observable == FloorObservable::kReflectance ? "_reflectance"
                       : data.observable == FloorObservable::kDensity     ? "_density"
                                                                          : "";
  out << "# synthetic floor data (tests/calibration/synthetic.cpp)\n";
  out << "time_s,spot,irradiance_W_m2,r" << suffix << ",g" << suffix << ",b" << suffix << "\n";
  for (const auto& spot : data.spots) {
    std::size_t k = 0;
    for (const auto& s : spot.samples) {
      while (k < spot.schedule.size() && spot.schedule[k].start < s.time) {
        out << num(spot.schedule[k].start) << "," << spot.name << ","
            << num(spot.irradiance_at(spot.schedule[k].start)) << ",,,\n";
        ++k;
      }
      while (k < spot.schedule.size() && spot.schedule[k].start <= s.time) ++k;
      out << num(s.time) << "," << spot.name << "," << num(spot.irradiance_at(s.time));
      for (int c = 0; c < kChannels; ++c) out << "," << (s.observed[c] ? num(s.value[c]) : "");
      out << "\n";
    }
  }
  return out.str();
}

TrackingData synthetic_tracking(const MotionParameters& truth,
                                const SyntheticMotionOptions& options, core::RandomStream& rng) {
  TrackingData data;
  data.description = "synthetic tracking log";
  const double scale = truth.speed_factor;
  const auto samples = static_cast<int>(std::floor(options.duration / options.sample_period));
  for (int r = 0; r < options.robots; ++r) {
    TrackedRobot robot;
    robot.name = "epuck" + std::to_string(r + 1);
    double left = 0.0, right = 0.0;
    double next_change = 0.0;
    MotionState<double> s{rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.0, 3.0),
                          0.0, 0.0};
    for (int i = 0; i <= samples; ++i) {
      const double t = i * options.sample_period;
      if (t >= next_change - 1e-12) {
        const double pick = rng.uniform();
        if (pick < 0.3) {  // straight
          left = right = rng.uniform(0.03, 0.12);
        } else if (pick < 0.5) {  // spin in place
          left = rng.uniform(0.03, 0.08) * (rng.bernoulli(0.5) ? 1 : -1);
          right = -left;
        } else if (pick < 0.9) {  // arc
          left = rng.uniform(-0.04, 0.12);
          right = rng.uniform(-0.04, 0.12);
        } else {  // stop
          left = right = 0.0;
        }
        next_change = t + options.command_period * rng.uniform(0.5, 1.5);
        if (i == 0) {
          s.left = scale * left;
          s.right = scale * right;
        }
      }
      TrackedPose pose;
      pose.time = t;
      pose.x = s.x + options.position_sigma * rng.gaussian();
      pose.y = s.y + options.position_sigma * rng.gaussian();
      pose.yaw = s.yaw + options.yaw_sigma * rng.gaussian();
      if (rng.bernoulli(options.outlier_fraction)) {
        // A tracker mix-up: the pose jumps by centimetres.
        pose.x += rng.uniform(-0.1, 0.1);
        pose.y += rng.uniform(-0.1, 0.1);
        pose.yaw += rng.uniform(-1.0, 1.0);
      }
      // Trackers report the heading wrapped to (−π, π].
      pose.yaw = std::remainder(pose.yaw, 2 * std::numbers::pi);
      pose.command_left = left;
      pose.command_right = right;
      pose.line = i;
      robot.poses.push_back(pose);
      advance_motion(s, scale, truth.wheel_separation, std::max(truth.motor_time_constant, 1e-9),
                     truth.lateral_slip, left, right, options.sample_period, 0.0005);
    }
    data.robots.push_back(std::move(robot));
  }
  return data;
}

std::string tracking_table_csv(const TrackingData& data) {
  std::ostringstream out;
  out << "# synthetic tracking log (tests/calibration/synthetic.cpp)\n";
  out << "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n";
  for (const auto& robot : data.robots) {
    for (const auto& p : robot.poses) {
      out << num(p.time) << "," << robot.name << "," << num(p.x) << "," << num(p.y) << ","
          << num(p.yaw) << "," << num(p.command_left) << "," << num(p.command_right) << "\n";
    }
  }
  return out.str();
}

}  // namespace habanero::calibration::testing
