#pragma once
// The e-puck's UV module (docs/sources.md §4): a row of down-facing UV LEDs at the rear of the robot
// that lays the photochromic pheromone, and the radiometry of one LED.
//
// Each LED is a point source with a generalised Lambertian pattern
//     I(θ) = I₀ cos^m θ,   m = −ln 2 / ln cos θ½,   I₀ = (m + 1) P / (2π),
// θ the angle from the LED's axis, θ½ the half-intensity half-angle, P the radiant power (the
// normalisation makes ∫ I dΩ over the front hemisphere equal P). The irradiance on the floor at p
// from an LED at s is E = I(θ) cos ψ / r², r = |p − s|, ψ the angle of incidence.
//
// Loaded from models/optics/uv-ring.xml (root <uv_module>); every problem of a file is reported
// with file:line (core::ModelReader) and thrown as core::ModelError.
#include <Eigen/Core>
#include <numbers>
#include <string>
#include <vector>

#include "core/model.h"

namespace habanero::optics {

/// Full scale of the LED driver's 8-bit PWM.
inline constexpr int kUvPwmFullScale = 255;

/// One UV LED of the module, in the robot frame: x forward, y left, z up, origin on the floor
/// under the midpoint of the wheel axle.
struct UvLed {
  /// Number printed on the module (1 centre, even to the left, odd to the right).
  int id = 0;
  /// Position of the emitter, metres, robot frame (z > 0: above the floor).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Unit vector of the optical axis, robot frame; points below the horizon (z < 0).
  Eigen::Vector3d axis{0.0, 0.0, -1.0};
  /// Half-intensity half-angle θ½, radians, in (0, π/2).
  double half_angle = 0.0;
  /// Radiant power emitted at full PWM (255), watts, >= 0.
  double power = 0.0;
  /// "file:line" of the <led> element, for messages about this LED.
  std::string origin;

  /// Lambertian order m = −ln 2 / ln cos θ½ (1 for θ½ = 60°, the ideal Lambertian emitter).
  double lambertian_order() const;
};

struct UvModuleModel {
  /// Name of the module (informative).
  std::string name;
  /// LEDs in file order.
  std::vector<UvLed> leds;
  /// Ids of the LEDs lit in the "thin" and "thick" trail modes.
  std::vector<int> thin;
  std::vector<int> thick;
  /// Duty cycle the driver applies to every lit LED, 0..255. Radiant power scales as
  /// pwm / 255 (a guess: LED output is linear in the average current, and a PWM driver's average
  /// current is linear in the duty cycle; not measured on the module).
  int pwm = 0;

  // Numerical settings of the footprint (optics/uv_footprint.h); the defaults are those of
  // models/optics/uv-ring.xml, for models built in code.
  /// Sub-samples per cell side when tracing the footprint (S × S rays per LED per cell), 1..32.
  int supersampling = 4;
  /// Cells whose irradiance is below this fraction of the brightest LED's peak irradiance
  /// I₀ / h² are dropped from the kernel. In (0, 1).
  double relative_cutoff = 3e-3;
  /// Tilt quantisation of the kernel cache, radians, in [0.01°, 10°].
  double tilt_step = 0.5 * std::numbers::pi / 180.0;
  /// No footprint cell lies farther than this from an LED's foot point, metres (> 0).
  double max_radius = 0.2;
  /// Most tilted kernels kept by a footprint cache (the level ones are always kept), >= 1.
  int cache_size = 64;

  /// The LED with this id, nullptr if none.
  const UvLed* led(int id) const;
  /// Radiant power of `led` at the driver's PWM, watts: P · pwm / 255.
  double radiant_power(const UvLed& led) const;

  /// Every rule the values break, as "field = value: rule"; empty if the model is usable. For
  /// models built in code; files are checked (with line numbers) by the loader.
  std::vector<std::string> validate() const;
};

/// Reads a <uv_module> document. Every problem is reported with file:line; throws
/// core::ModelError listing them all.
UvModuleModel load_uv_module_model(const core::ModelDocument& document);

// Radiometry of one LED (docs/sources.md §4).

/// Lambertian order m = −ln 2 / ln cos θ½ for a half-intensity half-angle in (0, π/2), radians.
double lambertian_order(double half_angle);
/// On-axis radiant intensity I₀ = (m + 1) P / (2π), W/sr, of a source of radiant power P (W)
/// and Lambertian order m.
double on_axis_intensity(double power, double order);
/// Radiant intensity I(θ) = I₀ cos^m θ, W/sr, at angle θ from the axis given by its cosine
/// (0 behind the emitter, cos θ <= 0).
double radiant_intensity(double on_axis, double order, double cos_theta);
/// Irradiance E = I(θ) cos ψ / r², W/m², on the floor plane z = 0 (normal +z) at `point` from a
/// point source at `source` (z > 0) with unit `axis`, on-axis intensity I₀ (W/sr) and order m.
/// No occlusion. 0 if the point is behind the emitter or the source is not above the floor.
double floor_irradiance(const Eigen::Vector3d& source, const Eigen::Vector3d& axis, double on_axis,
                        double order, const Eigen::Vector2d& point);

}  // namespace habanero::optics
