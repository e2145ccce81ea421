#pragma once
// Parameters of a photochromic floor coating (models/floor/*.xml), docs/sources.md §3.
//
// The coating holds a pigment that a UV photon switches from its colourless form A to its coloured
// form B; B reverts thermally. The pigment sits in two environments of the binder that fade at
// different rates (the bi-exponential fading of photochromes in polymers), so it is described as
// two populations sharing the photochemistry but not the thermal rate. For each population p,
// with x_p its coloured fraction and c_p its colourable fraction (both fractions of the cell's
// whole pigment):
//
//     dx_p/dt = k_uv (c_p − x_p) − k_p x_p,      k_uv = colouring_per_irradiance · E,
//     dc_p/dt = −β k_uv (c_p − x_p),             β = fatigue_per_conversion,
//
// with c_p = share_p initially. The coloured fraction seen by the camera is x = Σ_p x_p ∈ [0, 1].
// Every value is a calibration target; the shipped file gives its source or says "guess".
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/model.h"

namespace habanero::photochromic {

/// The two pigment populations of the bi-exponential fading.
enum class Population { kFast = 0, kSlow = 1 };
inline constexpr int kPopulations = 2;

/// Molar gas constant, J/(mol K) (CODATA 2018, exact): a universal constant, not a material one.
inline constexpr double kGasConstant = 8.314462618;

/// exp(−E_a/R · (1/T − 1/T_ref)): how much faster a thermally activated rate runs at
/// `temperature` than at `reference_temperature` (Arrhenius law; kelvin, J/mol).
double arrhenius_factor(double activation_energy, double reference_temperature, double temperature);

struct PhotochromicMaterial {
  /// Name of the material (informative).
  std::string name;

  // Photo-colouring.
  /// Photo-colouring rate per unit UV irradiance, m^2/J: k_uv [1/s] = this · E [W/m^2]. It lumps
  /// quantum yield, absorption cross-section and photon energy (Φσ/hν) of the optically thin
  /// limit; only its product with the LED irradiance is identifiable from floor data.
  double colouring_per_irradiance = 0.0;

  // Thermal fading (bi-exponential: two populations).
  /// Fraction of the colourable pigment in the fast-fading population, in [0, 1].
  double fast_share = 0.0;
  /// Thermal fading rate of the fast population at the reference temperature, 1/s.
  double fast_fading_rate = 0.0;
  /// Thermal fading rate of the slow population at the reference temperature, 1/s
  /// (<= fast_fading_rate).
  double slow_fading_rate = 0.0;

  // Temperature dependence (optional).
  /// When false the fading rates are the reference rates whatever the temperature.
  bool arrhenius = false;
  /// Activation energies of thermal fading, J/mol (66–85 kJ/mol for spirooxazines in polymer).
  double fast_activation_energy = 0.0;
  double slow_activation_energy = 0.0;
  /// Temperature at which the fading rates above hold, K.
  double reference_temperature = 298.15;
  /// Temperature of the floor, K.
  double temperature = 298.15;

  // Fatigue (optional).
  /// Colourable pigment destroyed per unit of photo-conversion (dimensionless, in [0, 1]): each
  /// A→B conversion of an amount n of pigment also destroys β n of the colourless form, so N full
  /// colouring cycles leave about (1 − β)^N of the pigment colourable. 0 disables fatigue.
  double fatigue_per_conversion = 0.0;

  // Appearance, per camera channel (R, G, B).
  /// Reflectance of the uncoloured (white) floor, in (0, 1].
  Eigen::Vector3d white_reflectance = Eigen::Vector3d::Zero();
  /// Single-pass optical density of the fully coloured coating (x = 1), >= 0. Light crosses the
  /// coating twice, so R_c = R_white,c · 10^(−2 · density_c · x) (Beer–Lambert).
  Eigen::Vector3d coloured_density = Eigen::Vector3d::Zero();

  // Detection.
  /// The camera sees magenta where the green reflectance has dropped by more than this fraction
  /// of the white floor's, in (0, 1). A camera-side parameter kept with the material because
  /// together with coloured_density it fixes the coloured fraction that is still visible.
  double detection_green_drop = 0.0;

  /// Share of the colourable pigment in population p.
  double share(Population p) const;
  /// Thermal fading rate of population p at the material's temperature, 1/s.
  double fading_rate(Population p) const { return fading_rate(p, temperature); }
  /// Thermal fading rate of population p at `kelvin` (the reference rate if Arrhenius is off).
  double fading_rate(Population p, double kelvin) const;

  /// Every rule the values break, as "field = value: rule"; empty if the material is usable.
  /// For materials built in code; files are checked (with line numbers) by the loader.
  std::vector<std::string> validate() const;
};

/// Reads a <material> document. Every problem is reported with file:line; throws
/// core::ModelError listing them all.
PhotochromicMaterial load_photochromic_material(const core::ModelDocument& document);

}  // namespace habanero::photochromic
