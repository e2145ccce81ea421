#include "calibration/samples.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "core/random.h"

namespace habanero::calibration {

namespace {

struct Pulse {
  double start;       // s
  double duration;    // s
  double irradiance;  // W/m^2, as logged
};

std::string fixed(double v, int decimals) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

std::string g(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

// IEC 61966-2-1 sRGB encoding of a linear value in [0, 1].
double srgb_encode(double linear) {
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

}  // namespace

std::string make_sample_floor_csv(std::uint64_t seed, const SampleFloorTruth& truth) {
  core::RandomStream rng(seed, "samples/floor");
  // Pulses on the frame grid, so a row's logged irradiance holds exactly until the next frame.
  const std::vector<std::string> names = {"weak", "medium", "strong", "trail"};
  // A minute of white floor first (what the fit learns the white reflectance from), then
  // weak, medium and strong exposures that saturate to different degrees.
  std::vector<std::vector<Pulse>> spots = {
      {{60.0, 60.0, 0.3}, {340.0, 30.0, 0.3}},
      {{60.0, 10.0, 3.0}, {240.0, 3.0, 3.0}, {440.0, 20.0, 3.0}},
      {{60.0, 2.0, 30.0}, {190.0, 0.5, 30.0}, {340.0, 5.0, 30.0}},
      {},
  };
  // Repeated short passes, like a robot's trail laid again and again.
  for (double t = 60.0; t <= 540.0; t += 40.0) spots[3].push_back({t, 0.5, 60.0});
  // The LED's real output drifts from pulse to pulse; the log keeps the nominal value.
  std::vector<std::vector<double>> drift(spots.size());
  for (std::size_t s = 0; s < spots.size(); ++s) {
    for (std::size_t p = 0; p < spots[s].size(); ++p) {
      drift[s].push_back(1.0 + truth.led_drift * rng.gaussian());
    }
  }
  const std::size_t populations = truth.shares.size();
  std::vector<std::vector<double>> x(spots.size(), std::vector<double>(populations, 0.0));

  std::ostringstream out;
  out << "# Habanero sample floor data: SYNTHETIC, not a recording (no recording of the floor\n"
         "# exists). Made by calibration/tools/make_samples (calibration/samples.cpp), seed "
      << seed << ".\n";
  out << "# Process (deliberately not the fitted two-population model):\n";
  out << "#  kinetics: " << populations << " pigment populations, shares";
  for (double s : truth.shares) out << " " << g(s);
  out << ", fading rates";
  for (double k : truth.fading_rates) out << " " << g(k);
  out << " 1/s, colouring " << g(truth.colouring_per_irradiance)
      << " m^2/J; exact steps between pulse edges;\n";
  out << "#  each pulse's real irradiance = logged x (1 + " << g(truth.led_drift)
      << " N(0,1)) (LED drift);\n";
  out << "#  appearance: R_c = white_c 10^(-2 density_c x), white " << g(truth.white[0]) << " "
      << g(truth.white[1]) << " " << g(truth.white[2]) << ", density " << g(truth.density[0]) << " "
      << g(truth.density[1]) << " " << g(truth.density[2]) << ";\n";
  out << "#  camera: linear L = 255 R (1 + " << g(truth.exposure_jitter) << " N) per frame, + N(0, "
      << g(truth.read_noise) << "^2 + " << g(truth.shot_noise)
      << " L), sRGB-encoded, rounded to 0..255;\n";
  out << "#  " << g(100 * truth.outlier_fraction)
      << " % of (frame, spot) values hit by a glint (+40..90) or a shadow (x 0.4..0.7).\n";
  out << "# Rows: one per frame and spot; irradiance holds from the row until the spot's next "
         "row.\n";
  out << "time_s,spot,irradiance_W_m2,r,g,b\n";

  const auto frames = static_cast<int>(std::lround(truth.duration / truth.frame_period));
  for (int f = 0; f <= frames; ++f) {
    const double t = f * truth.frame_period;
    const double gain = 1.0 + truth.exposure_jitter * rng.gaussian();
    for (std::size_t s = 0; s < spots.size(); ++s) {
      double coloured = 0.0;
      for (double v : x[s]) coloured += v;
      int value[3];
      for (int c = 0; c < 3; ++c) {
        const double reflectance =
            truth.white[c] * std::pow(10.0, -2.0 * truth.density[c] * coloured);
        double linear = 255.0 * reflectance * gain;
        linear += std::sqrt(truth.read_noise * truth.read_noise +
                            truth.shot_noise * std::max(linear, 0.0)) *
                  rng.gaussian();
        const double encoded = 255.0 * srgb_encode(std::clamp(linear / 255.0, 0.0, 1.0));
        value[c] = static_cast<int>(std::lround(encoded));
      }
      if (rng.bernoulli(truth.outlier_fraction)) {
        const bool glint = rng.bernoulli(0.5);
        const double amount = glint ? rng.uniform(40.0, 90.0) : rng.uniform(0.4, 0.7);
        for (int& v : value) v = static_cast<int>(std::lround(glint ? v + amount : v * amount));
      }
      double logged = 0.0;
      for (const Pulse& p : spots[s]) {
        if (t >= p.start - 1e-9 && t < p.start + p.duration - 1e-9) logged = p.irradiance;
      }
      out << fixed(t, 1) << "," << names[s] << "," << g(logged);
      for (int v : value) out << "," << std::clamp(v, 0, 255);
      out << "\n";

      // Evolve to the next frame, split at pulse edges (exact closed forms per population).
      const double t1 = t + truth.frame_period;
      std::vector<double> edges = {t, t1};
      for (const Pulse& p : spots[s]) {
        for (double e : {p.start, p.start + p.duration}) {
          if (e > t && e < t1) edges.push_back(e);
        }
      }
      std::sort(edges.begin(), edges.end());
      for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
        const double mid = 0.5 * (edges[k] + edges[k + 1]);
        const double dt = edges[k + 1] - edges[k];
        double e = 0.0;
        for (std::size_t p = 0; p < spots[s].size(); ++p) {
          const Pulse& pulse = spots[s][p];
          if (mid >= pulse.start && mid < pulse.start + pulse.duration) {
            e = pulse.irradiance * drift[s][p];
          }
        }
        const double k_uv = truth.colouring_per_irradiance * e;
        for (std::size_t p = 0; p < populations; ++p) {
          const double rate = k_uv + truth.fading_rates[p];
          const double steady = truth.shares[p] * k_uv / rate;
          x[s][p] = steady + (x[s][p] - steady) * std::exp(-rate * dt);
        }
      }
    }
  }
  return out.str();
}

std::string make_sample_tracking_csv(std::uint64_t seed, const SampleTrackingTruth& truth) {
  core::RandomStream rng(seed, "samples/tracking");
  constexpr double kNominalRadius = 0.0205;  // models/epuck.xml: commands refer to it
  constexpr double kCommandLimit = 0.12;     // m/s, RM 4.1 clamp
  constexpr double kStep = 0.001;            // s, Euler step of the generator
  const double scale = truth.wheel_radius / kNominalRadius;

  std::ostringstream out;
  out << "# Habanero sample tracking log: SYNTHETIC, not a recording (no recording exists).\n"
         "# Made by calibration/tools/make_samples (calibration/samples.cpp), seed "
      << seed << ".\n";
  out << "# Process: " << truth.robots << " e-pucks, " << g(truth.duration)
      << " s each; commands change every 0.5-3 s (straight, spin, arc, stop, turn back\n"
         "#  near the edge of a 0.9 m arena), held per "
      << g(truth.control_period)
      << " s control step and perturbed per step by RM 4.1\n"
         "#  wheel noise x (1 + "
      << g(truth.wheel_noise) << " N) (not logged: the log has the commands);\n";
  out << "#  rim speed = (r / 0.0205) x command through a first-order lag tau "
      << g(truth.motor_time_constant) << " s; r = " << g(truth.wheel_radius) << " m, separation "
      << g(truth.wheel_separation) << " m,\n#  lateral slip " << g(truth.lateral_slip)
      << " s (v_lat = -slip v omega); Euler steps of 1 ms;\n";
  out << "#  tracker every " << g(truth.tracker_period) << " s: N(0, " << g(truth.position_noise)
      << " m) and N(0, " << g(truth.yaw_noise)
      << " rad), rounded to 0.1 mm and 0.001 rad, yaw wrapped to (-pi, pi];\n";
  out << "#  " << g(100 * truth.outlier_fraction)
      << " % of poses are marker mix-ups (jumps of 2-8 cm and 0.2-1 rad).\n";
  out << "# Commands (m/s at the nominal 0.0205 m radius) hold from the row until the robot's "
         "next row.\n";
  out << "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n";

  const auto steps_per_control = static_cast<int>(std::lround(truth.control_period / kStep));
  const auto steps_per_sample = static_cast<int>(std::lround(truth.tracker_period / kStep));
  const auto total_steps = static_cast<int>(std::lround(truth.duration / kStep));
  for (int r = 0; r < truth.robots; ++r) {
    const std::string name = "epuck" + std::to_string(r + 1);
    double x = rng.uniform(-0.3, 0.3), y = rng.uniform(-0.3, 0.3);
    double yaw = rng.uniform(-std::numbers::pi, std::numbers::pi);
    double left = 0.0, right = 0.0;              // logged commands
    double noisy_left = 0.0, noisy_right = 0.0;  // what the motors get this control step
    double u_left = 0.0, u_right = 0.0;          // rim speeds (the robot starts at rest)
    double next_change = 1.0;                    // it also stands still for the first second
    for (int k = 0; k <= total_steps; ++k) {
      const double t = k * kStep;
      if (k % steps_per_control == 0) {
        if (t >= next_change - 1e-9) {
          const bool outside = std::hypot(x, y) > 0.4;
          const double outward = std::cos(yaw - std::atan2(y, x));
          const double pick = rng.uniform();
          if (outside && outward > 0) {  // turn back towards the middle
            left = -0.06;
            right = 0.06;
          } else if (pick < 0.3) {
            left = right = rng.uniform(0.03, kCommandLimit);
          } else if (pick < 0.5) {
            left = rng.uniform(0.03, 0.08) * (rng.bernoulli(0.5) ? 1 : -1);
            right = -left;
          } else if (pick < 0.9) {
            left = rng.uniform(-0.04, kCommandLimit);
            right = rng.uniform(-0.04, kCommandLimit);
          } else {
            left = right = 0.0;
          }
          next_change = t + rng.uniform(0.5, 3.0);
        }
        noisy_left = left * (1.0 + truth.wheel_noise * rng.gaussian());
        noisy_right = right * (1.0 + truth.wheel_noise * rng.gaussian());
      }
      if (k % steps_per_sample == 0) {
        double tx = x + truth.position_noise * rng.gaussian();
        double ty = y + truth.position_noise * rng.gaussian();
        double tyaw = yaw + truth.yaw_noise * rng.gaussian();
        if (rng.bernoulli(truth.outlier_fraction)) {
          const double jump = rng.uniform(0.02, 0.08),
                       angle = rng.uniform(0.0, 2 * std::numbers::pi);
          tx += jump * std::cos(angle);
          ty += jump * std::sin(angle);
          tyaw += rng.uniform(0.2, 1.0) * (rng.bernoulli(0.5) ? 1 : -1);
        }
        tyaw = std::remainder(tyaw, 2 * std::numbers::pi);
        out << fixed(t, 3) << "," << name << "," << fixed(tx, 4) << "," << fixed(ty, 4) << ","
            << fixed(tyaw, 3) << "," << fixed(left, 4) << "," << fixed(right, 4) << "\n";
      }
      // One Euler step of the motors and the body.
      u_left += (scale * noisy_left - u_left) * (kStep / truth.motor_time_constant);
      u_right += (scale * noisy_right - u_right) * (kStep / truth.motor_time_constant);
      const double v = 0.5 * (u_left + u_right);
      const double omega = (u_right - u_left) / truth.wheel_separation;
      const double lateral = -truth.lateral_slip * v * omega;
      x += (v * std::cos(yaw) - lateral * std::sin(yaw)) * kStep;
      y += (v * std::sin(yaw) + lateral * std::cos(yaw)) * kStep;
      yaw += omega * kStep;
    }
  }
  return out.str();
}

}  // namespace habanero::calibration
