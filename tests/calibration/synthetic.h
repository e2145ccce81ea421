#pragma once
// Synthetic calibration data drawn from the very models the fits assume (two pigment
// populations simulated by photochromic::PhotochromicField; differential-drive kinematics with
// a first-order motor lag and lateral slip), with Gaussian noise and optional outliers: what a
// round trip needs to check that the fits recover known parameters inside their intervals.
// The shipped sample files are made differently, by calibration/samples.h.
#include <map>
#include <string>
#include <vector>

#include "calibration/fit_motion.h"
#include "calibration/floor_data.h"
#include "core/random.h"
#include "photochromic/material.h"

namespace habanero::calibration::testing {

/// One UV pulse on a spot.
struct Pulse {
  double start;       ///< s
  double duration;    ///< s
  double irradiance;  ///< W/m^2
};

struct SyntheticFloorOptions {
  std::vector<std::vector<Pulse>> spots;  ///< pulses of each spot
  double duration = 300.0;                ///< s of observation per spot
  double sample_period = 0.5;             ///< s
  FloorObservable observable = FloorObservable::kLinear8;
  double noise_sigma = 1.5;       ///< Gaussian noise, in the observable's unit
  double outlier_fraction = 0.0;  ///< share of values replaced by gross errors
};

/// Spots with a weak, a medium and a strong exposure each repeated, so colouring rate, both
/// fading rates and the saturated density are all identifiable.
SyntheticFloorOptions default_floor_options();

/// The material's parameters by the names the photochromic fit reports them under.
std::map<std::string, double> truth_of(const photochromic::PhotochromicMaterial& m);

/// A ground truth drawn at random from plausible ranges (rates an order of magnitude apart).
photochromic::PhotochromicMaterial random_material(core::RandomStream& rng);

/// Data from `truth` on the schedule of `options`, simulated through PhotochromicField.
FloorData synthetic_floor(const photochromic::PhotochromicMaterial& truth,
                          const SyntheticFloorOptions& options, core::RandomStream& rng);
/// The same data as a spot table (CSV text), for tests that go through the loader.
std::string floor_table_csv(const FloorData& data);

struct SyntheticMotionOptions {
  int robots = 2;
  double duration = 60.0;         ///< s per robot
  double sample_period = 0.05;    ///< tracker period, s
  double command_period = 1.0;    ///< mean time between command changes, s
  double position_sigma = 0.001;  ///< tracker noise, m
  double yaw_sigma = 0.01;        ///< tracker noise, rad
  double outlier_fraction = 0.0;
};

/// A tracking log of robots driving random piecewise-constant commands, integrated with the
/// motion model of calibration/fit_motion.h at `truth`.
TrackingData synthetic_tracking(const MotionParameters& truth,
                                const SyntheticMotionOptions& options, core::RandomStream& rng);
std::string tracking_table_csv(const TrackingData& data);

}  // namespace habanero::calibration::testing
