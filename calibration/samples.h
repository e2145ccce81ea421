#pragma once
// Generators of the shipped sample data (models/data/), written by calibration/tools/
// make_samples. No recording of the real floor or robots exists (docs/sources.md §6), so the samples
// are synthetic, and made on purpose with a process the fits do NOT assume, so that fitting
// them shows how the fits behave on imperfect data:
//
// floor (sample-floor-spots.csv): THREE pigment populations (the fit has two; the third is very
//   slow and small), each pulse's real irradiance off the logged one by a few per cent (LED
//   drift), a camera with exposure jitter, read and shot noise in linear light, then sRGB
//   encoding and 8-bit rounding, and 2 % of frames hit by glints or shadows.
// tracking (sample-tracking.csv): wheel speeds perturbed every 100 ms control step by the
//   RM 4.1 multiplicative noise (process noise the fit does not model), a first-order motor
//   lag, worn tyres (smaller radius), a wider effective axle and lateral slip, integrated by
//   Euler steps of 1 ms; a 20 Hz tracker with Gaussian noise, 0.1 mm / 0.001 rad rounding and
//   1 % marker mix-ups.
// Both are deterministic functions of their seed (core::RandomStream), so a test can check
// that the shipped files are exactly what the documented process makes.
#include <cstdint>
#include <string>
#include <vector>

namespace habanero::calibration {

struct SampleFloorTruth {
  double colouring_per_irradiance = 0.45;  ///< m^2/J, shared by the populations
  std::vector<double> shares = {0.56, 0.41, 0.03};
  std::vector<double> fading_rates = {0.25, 0.045, 0.003};  ///< 1/s
  double white[3] = {0.86, 0.84, 0.83};
  double density[3] = {0.07, 0.52, 0.14};
  double led_drift = 0.03;         ///< relative σ of each pulse's irradiance
  double exposure_jitter = 0.004;  ///< relative σ of the frame gain
  double read_noise = 1.2;         ///< σ, linear counts
  double shot_noise = 0.06;        ///< variance per linear count
  double outlier_fraction = 0.02;  ///< frames with a glint or a shadow
  double frame_period = 0.5;       ///< s
  double duration = 600.0;         ///< s
};

struct SampleTrackingTruth {
  double wheel_radius = 0.0201;       ///< m (nominal 0.0205: worn O-rings)
  double wheel_separation = 0.0555;   ///< m (nominal 0.053: contact on the tyre edge)
  double motor_time_constant = 0.06;  ///< s
  double lateral_slip = 0.02;         ///< s
  double wheel_noise = 0.05;          ///< RM 4.1 multiplicative σ per control step
  double position_noise = 0.0007;     ///< tracker σ, m
  double yaw_noise = 0.0105;          ///< tracker σ, rad (0.6 degree)
  double outlier_fraction = 0.01;
  double control_period = 0.1;   ///< s
  double tracker_period = 0.05;  ///< s
  double duration = 90.0;        ///< s per robot
  int robots = 2;
};

/// The text of models/data/sample-floor-spots.csv for `seed`.
std::string make_sample_floor_csv(std::uint64_t seed, const SampleFloorTruth& truth = {});
/// The text of models/data/sample-tracking.csv for `seed`.
std::string make_sample_tracking_csv(std::uint64_t seed, const SampleTrackingTruth& truth = {});

/// Seeds of the shipped files.
inline constexpr std::uint64_t kSampleFloorSeed = 20240611;
inline constexpr std::uint64_t kSampleTrackingSeed = 20240612;

}  // namespace habanero::calibration
