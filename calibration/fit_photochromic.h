#pragma once
// Fitting the photochromic floor model (photochromic/material.h, docs/sources.md §3) to spot colour
// series, and writing the result as a material file (the schema of models/floor/phormica.xml).
//
// Model: every spot starts with fresh pigment, x = 0. Between events the irradiance is constant
// and the two pigment populations evolve exactly (photochromic/kinetics.h, evaluated with Ceres
// jets, so derivatives are exact too). A sample at time t sees
//     R_c = R_white,c · 10^(−2 D_c x(t)),   x = x_fast + x_slow,
// predicted in the data's unit: 255·sRGB(R_c), 255·R_c, R_c, or the density 2 D_c x.
//
// Parameters (internal scale): colouring per irradiance, fast and slow fading rates, the
// densities (log); fast share, white reflectances, fatigue (logit). Temperature dependence is
// not fitted: the rates are the material's reference rates, so data must be recorded at the
// reference temperature of the prior (see docs/calibration.md). Fatigue is fitted on request.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "calibration/estimation.h"
#include "calibration/floor_data.h"
#include "photochromic/material.h"

namespace habanero::calibration {

struct PhotochromicFitOptions {
  FitOptions fit;
  /// Fit fatigue_per_conversion (needs many colouring cycles); otherwise hold the prior's.
  bool fit_fatigue = false;
  /// Extra starting points: the prior's colouring rate and fading rates scaled by each of
  /// these factors, besides the prior itself. The best final cost wins. Kinetic fits have
  /// local minima (fast and slow populations trading places, a rate running off to where it
  /// no longer matters), so a few starts are cheap insurance.
  std::vector<double> start_factors = {0.2, 5.0};

  std::vector<std::string> validate() const;
};

/// Model and data of one spot at its samples, for plots and checks.
struct SpotPrediction {
  std::string spot;
  std::vector<double> time;                              ///< s
  std::vector<double> irradiance;                        ///< in force just after the sample, W/m^2
  std::vector<double> coloured;                          ///< model x at the sample
  std::vector<std::array<double, kChannels>> observed;   ///< NaN where not observed
  std::vector<std::array<double, kChannels>> predicted;  ///< in the data's unit
  std::vector<std::array<bool, kChannels>> outlier;
};

struct PhotochromicFit {
  /// The prior with every fitted value replaced.
  photochromic::PhotochromicMaterial material;
  FitSummary summary;
  FloorObservable observable = FloorObservable::kSrgb8;
  std::vector<SpotPrediction> spots;
};

/// Fits `data`; the prior gives starting values, the values not fitted (temperature
/// dependence, detection threshold, fatigue unless requested, the white reflectance for
/// density data) and the channels the data lacks. Throws core::UsageError for bad options.
PhotochromicFit fit_photochromic(const FloorData& data,
                                 const photochromic::PhotochromicMaterial& prior,
                                 const PhotochromicFitOptions& options);

/// Observation predicted for one channel at coloured fraction x (see the header comment).
template <typename T>
T predict_observation(FloorObservable observable, const T& white, const T& density, const T& x) {
  using std::exp;
  using std::pow;
  const double kLn10 = 2.302585092994046;
  if (observable == FloorObservable::kDensity) return 2.0 * density * x;
  const T reflectance = white * exp(-2.0 * kLn10 * density * x);
  switch (observable) {
    case FloorObservable::kSrgb8:
      // IEC 61966-2-1 sRGB transfer function.
      if (reflectance <= 0.0031308) return 255.0 * 12.92 * reflectance;
      return 255.0 * (1.055 * pow(reflectance, 1.0 / 2.4) - 0.055);
    case FloorObservable::kLinear8:
      return 255.0 * reflectance;
    default:
      return reflectance;
  }
}
/// Inverse of the sRGB transfer function on 8-bit values: linear reflectance-like value.
double srgb8_to_linear(double counts);

/// The material file of a fit: the schema of models/floor/phormica.xml, with the provenance
/// (data and its hash, residuals, standard errors, intervals, conditioning) in comments.
std::string material_xml(const PhotochromicFit& fit, const FloorData& data,
                         const std::string& prior_file);
/// Writes material_xml() atomically after checking that photochromic::load_photochromic_material
/// accepts it.
void write_material(const std::filesystem::path& path, const PhotochromicFit& fit,
                    const FloorData& data, const std::string& prior_file);

}  // namespace habanero::calibration
