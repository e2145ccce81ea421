// Tests of the UV module (docs/sources.md §4): the LED radiometry against closed forms, the traced
// footprint against the point-source law, energy bookkeeping against view factors computed here
// independently, the robot's own shadow, the tilt cache, the swept dose (continuity, energy,
// alignment with the floor grid), the shipped priors against the floor's trail assumption, and
// the model loader's error messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "core/simd.h"
#include "core/model.h"
#include "optics/uv_dose.h"
#include "optics/uv_footprint.h"
#include "optics/uv_module.h"
#include "photochromic/field.h"
#include "photochromic/material.h"

namespace habanero::optics {
namespace {

using photochromic::CellDose;
using photochromic::CellIndex;
using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180.0;

const std::filesystem::path kModels = HABANERO_MODELS_DIR;

// ---------------------------------------------------------------------------------------------
// Fixtures

// One LED at `position`, lit in both modes, at full PWM, written in code so the radiometry tests
// do not depend on the shipped priors.
UvModuleModel one_led(Eigen::Vector3d position, double half_angle_deg, double power,
                      double cutoff = 1e-7) {
  UvModuleModel m;
  m.name = "one";
  UvLed led;
  led.id = 1;
  led.position = position;
  led.half_angle = half_angle_deg * kDegree;
  led.power = power;
  led.origin = "code";
  m.leds.push_back(led);
  m.thin = {1};
  m.thick = {1};
  m.pwm = kUvPwmFullScale;
  m.supersampling = 4;
  m.relative_cutoff = cutoff;
  m.tilt_step = 0.5 * kDegree;
  m.max_radius = 0.5;
  m.cache_size = 64;
  return m;
}

// Light passes through the robot; the wheel separation still sets the roll pivot.
RobotOccluder transparent() {
  RobotOccluder r;
  r.wheel_separation = 0.053;
  r.enabled = false;
  return r;
}

// The e-puck's body and wheels from the shipped robot model (models/epuck.xml), read here with
// the bare XML API so this test needs no robot library. The robot model has no tyre width:
// 5 mm is the width of the prototype's cylinder wheels (docs/sources.md §2).
RobotOccluder epuck() {
  const auto doc = core::ModelDocument::load_file(kModels / "epuck.xml");
  const auto* body = doc.root()->FirstChildElement("body");
  const auto* wheels = doc.root()->FirstChildElement("wheels");
  RobotOccluder r;
  r.body_radius = body->DoubleAttribute("radius");
  r.body_bottom = body->DoubleAttribute("clearance");
  r.body_top = r.body_bottom + body->DoubleAttribute("height");
  r.wheel_radius = wheels->DoubleAttribute("radius");
  r.wheel_separation = wheels->DoubleAttribute("separation");
  r.wheel_width = 0.005;
  return r;
}

UvModuleModel shipped() {
  return load_uv_module_model(core::ModelDocument::load_file(kModels / "optics" / "uv-ring.xml"));
}

photochromic::PhotochromicMaterial phormica() {
  return photochromic::load_photochromic_material(
      core::ModelDocument::load_file(kModels / "floor" / "phormica.xml"));
}

// The dose of one short pass that leaves a cell just visible to the camera: while the robot
// passes, photo-colouring outruns thermal fading, so x = 1 − e^{−k D} with k the floor's
// colouring per irradiance (phormica.xml), and the camera sees x above detection_fraction.
double visible_dose(const photochromic::PhotochromicMaterial& m) {
  return -std::log(1.0 - photochromic::detection_fraction(m)) / m.colouring_per_irradiance;
}

// Gauss–Legendre nodes and weights on [-1, 1] (Newton on P_n), for reference integrals.
struct Quadrature {
  std::vector<double> x, w;
};
Quadrature gauss_legendre(int n) {
  Quadrature q;
  for (int i = 1; i <= n; ++i) {
    double z = std::cos(kPi * (i - 0.25) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double step = p1 / dp;
      z -= step;
      if (std::abs(step) < 1e-16) break;
    }
    q.x.push_back(z);
    q.w.push_back(2.0 / ((1.0 - z * z) * dp * dp));
  }
  return q;
}

// Irradiance of a downward point source at height h, horizontal distance rho (docs/sources.md §4):
// E = (m + 1) P h^{m+1} / (2π (ρ² + h²)^{(m+3)/2}).
double point_source(double power, double m, double h, double rho) {
  return (m + 1.0) * power * std::pow(h, m + 1.0) /
         (2.0 * kPi * std::pow(rho * rho + h * h, 0.5 * (m + 3.0)));
}

// ∫∫ f over [x0, x1] × [y0, y1], composite Gauss–Legendre with `panels` per side.
template <typename F>
double integrate(F f, double x0, double x1, double y0, double y1, int panels) {
  static const Quadrature q = gauss_legendre(12);
  double sum = 0.0;
  const double hx = (x1 - x0) / panels;
  const double hy = (y1 - y0) / panels;
  for (int a = 0; a < panels; ++a) {
    for (int b = 0; b < panels; ++b) {
      const double cx = x0 + (a + 0.5) * hx;
      const double cy = y0 + (b + 0.5) * hy;
      for (std::size_t i = 0; i < q.x.size(); ++i) {
        for (std::size_t j = 0; j < q.x.size(); ++j) {
          sum += q.w[i] * q.w[j] * f(cx + 0.5 * hx * q.x[i], cy + 0.5 * hy * q.x[j]);
        }
      }
    }
  }
  return sum * 0.25 * hx * hy;
}

double relative_error(double value, double expected) {
  return std::abs(value - expected) / std::abs(expected);
}

// A dose image of the floor: what a run deposits, summed per cell.
class DoseImage {
 public:
  explicit DoseImage(const FloorGrid& grid)
      : grid_(grid), dose_(static_cast<std::size_t>(grid.columns) * grid.rows, 0.0) {}
  void add(const std::vector<CellDose>& doses) {
    for (const CellDose& d : doses) {
      ASSERT_GE(d.cell.ix, 0);
      ASSERT_GE(d.cell.iy, 0);
      ASSERT_LT(d.cell.ix, grid_.columns);
      ASSERT_LT(d.cell.iy, grid_.rows);
      dose_[index(d.cell)] += d.dose;
    }
  }
  double at(CellIndex c) const { return dose_[index(c)]; }
  // The dose of the cell containing world point (x, y).
  double at_point(double x, double y) const {
    return at({static_cast<int>(std::floor((x - grid_.x_min) / grid_.cell_size)),
               static_cast<int>(std::floor((y - grid_.y_min) / grid_.cell_size))});
  }
  // Σ dose × cell area, joules.
  double energy() const {
    double sum = 0.0;
    for (double d : dose_) sum += d;
    return sum * grid_.cell_size * grid_.cell_size;
  }

 private:
  std::size_t index(CellIndex c) const {
    return static_cast<std::size_t>(c.iy) * grid_.columns + c.ix;
  }
  FloorGrid grid_;
  std::vector<double> dose_;
};

// A square floor of side 2 * half centred on the origin.
FloorGrid square_floor(double half, double cell) {
  const int n = static_cast<int>(std::lround(2.0 * half / cell));
  return {-half, -half, cell, n, n};
}

// Drives straight at `speed` along `yaw` through the origin, from -length/2 to +length/2, in
// sub-steps of dt, depositing the kernel's dose.
void drive_straight(const UvKernel& kernel, double speed, double yaw, double length, double dt,
                    const FloorGrid& grid, DoseImage& image, int* max_samples = nullptr) {
  UvDoseSweep sweep;
  std::vector<CellDose> doses;
  const int steps = static_cast<int>(std::lround(length / (speed * dt)));
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int k = 0; k < steps; ++k) {
    const double a = -0.5 * length + k * speed * dt;
    const double b = a + speed * dt;
    doses.clear();
    sweep.sweep(kernel, {a * c, a * s, yaw}, {b * c, b * s, yaw}, dt, grid, doses);
    image.add(doses);
    if (max_samples) *max_samples = std::max(*max_samples, sweep.last_samples());
  }
}

// Full width (m) of the part of a profile at or above `level`, edges interpolated linearly.
double width_above(const std::vector<double>& profile, double cell, double level) {
  std::size_t first = profile.size(), last = 0;
  for (std::size_t k = 0; k < profile.size(); ++k) {
    if (profile[k] >= level) {
      first = std::min(first, k);
      last = k;
    }
  }
  if (first > last || first == 0 || last + 1 == profile.size()) return 0.0;
  const double left = (profile[first] - level) / (profile[first] - profile[first - 1]);
  const double right = (profile[last] - level) / (profile[last] - profile[last + 1]);
  return (static_cast<double>(last - first) + left + right) * cell;
}

// ---------------------------------------------------------------------------------------------
// Radiometry

TEST(UvRadiometry, LambertianOrderAndHalfIntensity) {
  EXPECT_NEAR(lambertian_order(60.0 * kDegree), 1.0, 1e-12);  // the ideal Lambertian emitter
  for (double half : {10.0, 30.0, 45.0, 75.0}) {
    const double m = lambertian_order(half * kDegree);
    const double i0 = on_axis_intensity(1.0, m);
    EXPECT_NEAR(radiant_intensity(i0, m, std::cos(half * kDegree)), 0.5 * i0, 1e-12 * i0);
    EXPECT_EQ(radiant_intensity(i0, m, -0.1), 0.0);  // nothing behind the emitter
  }
}

TEST(UvRadiometry, IntensityIntegratesToThePower) {
  // ∫ I dΩ over the front hemisphere = 2π ∫ I₀ cos^m θ sin θ dθ must give back P.
  const Quadrature q = gauss_legendre(40);
  for (double half : {8.0, 30.0, 60.0, 80.0}) {
    const double m = lambertian_order(half * kDegree);
    const double power = 0.007;
    const double i0 = on_axis_intensity(power, m);
    double total = 0.0;
    for (std::size_t k = 0; k < q.x.size(); ++k) {
      const double theta = 0.25 * kPi * (q.x[k] + 1.0);
      total += q.w[k] * 0.25 * kPi * 2.0 * kPi * radiant_intensity(i0, m, std::cos(theta)) *
               std::sin(theta);
    }
    // (cos^0.4 at 80° is not smooth at the horizon: the quadrature converges to 1e-5 there.)
    EXPECT_NEAR(total, power, 1e-4 * power) << "half-angle " << half;
  }
}

TEST(UvRadiometry, FloorIrradianceOfATiltedSourceFollowsTheCosines) {
  // A source 1 cm up with its axis 40° off the vertical towards +x: at the floor point on the
  // axis θ = 0, ψ = 40°, r = h / cos 40°.
  const double h = 0.01, tilt = 40.0 * kDegree, m = 3.0, i0 = 0.002;
  const Eigen::Vector3d source(0.0, 0.0, h);
  const Eigen::Vector3d axis(std::sin(tilt), 0.0, -std::cos(tilt));
  const double r = h / std::cos(tilt);
  EXPECT_NEAR(floor_irradiance(source, axis, i0, m, {h * std::tan(tilt), 0.0}),
              i0 * std::cos(tilt) / (r * r), 1e-12);
  // Straight below: θ = 40°, ψ = 0.
  EXPECT_NEAR(floor_irradiance(source, axis, i0, m, {0.0, 0.0}),
              i0 * std::pow(std::cos(tilt), m) / (h * h), 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Footprint against the point-source law (no occlusion)

TEST(UvFootprint, SingleLedMatchesThePointSourceLaw) {
  const double h = 0.01, power = 0.005, cell = 0.0025;
  for (double half : {30.0, 60.0}) {
    const UvModuleModel model = one_led({0.0, 0.0, h}, half, power);
    const UvFootprint footprint(model, transparent(), cell);
    const UvKernel& k = footprint.level(UvMode::kThin);
    const double m = lambertian_order(half * kDegree);
    // Cell means of the law, integrated here to 1e-10 (12 × 12 Gauss points per cell).
    int checked = 0;
    for (int i = -12; i <= 12; i += 3) {
      for (int j = -12; j <= 12; j += 4) {
        const double exact = integrate(
            [&](double x, double y) { return point_source(power, m, h, std::hypot(x, y)); },
            i * cell, (i + 1) * cell, j * cell, (j + 1) * cell, 1);
        EXPECT_LT(relative_error(k.irradiance_at(i, j), exact / (cell * cell)), 0.01)
            << "half-angle " << half << " cell (" << i << ", " << j << ")";
        ++checked;
      }
    }
    EXPECT_EQ(checked, 63);
  }
}

TEST(UvFootprint, FineCellsMatchThePointValues) {
  // At 0.5 mm cells the cell mean is the point value at the centre to well within 1 %.
  const double h = 0.01, power = 0.005, cell = 0.0005;
  const UvModuleModel model = one_led({0.0, 0.0, h}, 30.0, power, 1e-4);
  const UvFootprint footprint(model, transparent(), cell);
  const UvKernel& k = footprint.level(UvMode::kThin);
  const double m = lambertian_order(30.0 * kDegree);
  for (double rho : {0.0, 0.002, 0.005, 0.01, 0.02}) {
    const int i = static_cast<int>(std::floor(rho / cell));
    const double centre = std::hypot((i + 0.5) * cell, 0.5 * cell);
    EXPECT_LT(relative_error(k.irradiance_at(i, 0), point_source(power, m, h, centre)), 0.01)
        << "rho " << rho;
  }
}

TEST(UvFootprint, AllThePowerReachesAnInfiniteFloor) {
  // A downward LED over an unbounded floor: the whole emitted power lands (geometric fraction 1);
  // the kernel loses only what its cutoff drops.
  for (double half : {20.0, 30.0, 45.0}) {
    const double power = 0.004;
    const UvFootprint footprint(one_led({0.0, 0.0, 0.01}, half, power, 1e-8), transparent(),
                                0.0025);
    const UvKernel& k = footprint.level(UvMode::kThick);
    EXPECT_LT(relative_error(k.floor_power(), power), 0.01) << "half-angle " << half;
    EXPECT_LE(k.floor_power(), power * (1.0 + 1e-3));
  }
}

TEST(UvFootprint, PowerOnASquareMatchesTheViewFactor) {
  const double h = 0.01, power = 0.004, cell = 0.001, a = 0.02;
  const int n = static_cast<int>(std::lround(a / cell));
  auto on_square = [&](const UvKernel& k) {
    double sum = 0.0;
    for (int i = -n; i < n; ++i) {
      for (int j = -n; j < n; ++j) sum += k.irradiance_at(i, j);
    }
    return sum * cell * cell;
  };
  {
    // Lambertian (m = 1): the fraction is the view factor from a differential area to a parallel
    // square centred below it, four rectangles with a corner under the source, each
    // (1 / 2π) [A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))], A = B = a / h.
    const UvFootprint footprint(one_led({0.0, 0.0, h}, 60.0, power, 1e-6), transparent(), cell);
    const double A = a / h;
    const double s = A / std::sqrt(1.0 + A * A);
    const double fraction = 4.0 / (2.0 * kPi) * 2.0 * s * std::atan(s);
    EXPECT_NEAR(fraction, 0.8311, 1e-4);
    EXPECT_LT(relative_error(on_square(footprint.level(UvMode::kThin)), fraction * power), 0.01);
  }
  {
    // θ½ = 30°: the reference is the law integrated over the square here.
    const double m = lambertian_order(30.0 * kDegree);
    const UvFootprint footprint(one_led({0.0, 0.0, h}, 30.0, power, 1e-6), transparent(), cell);
    const double expected =
        integrate([&](double x, double y) { return point_source(power, m, h, std::hypot(x, y)); },
                  -a, a, -a, a, 16);
    EXPECT_GT(expected, 0.9 * power);
    EXPECT_LT(expected, power);
    EXPECT_LT(relative_error(on_square(footprint.level(UvMode::kThin)), expected), 0.01);
  }
}

TEST(UvFootprint, CutoffDropsOnlyFaintCells) {
  const UvFootprint footprint(shipped(), epuck(), 0.0025);
  for (UvMode mode : {UvMode::kThin, UvMode::kThick}) {
    const UvKernel& k = footprint.level(mode);
    ASSERT_FALSE(k.empty());
    for (std::size_t q = 0; q < k.size(); ++q) {
      ASSERT_GE(k.irradiance(q), k.cutoff_irradiance());
    }
    // relative_cutoff (the model file's) of a single LED's peak I₀/h².
    const UvLed& led = *footprint.model().led(1);
    const double m = led.lambertian_order();
    const double peak = on_axis_intensity(footprint.model().radiant_power(led), m) /
                        (led.position.z() * led.position.z());
    EXPECT_NEAR(k.cutoff_irradiance(), footprint.model().relative_cutoff * peak, 1e-12);
  }
  EXPECT_TRUE(footprint.level(UvMode::kNone).empty());
}

// ---------------------------------------------------------------------------------------------
// Occlusion

TEST(UvFootprint, BodyShadowsTheFloorUnderIt) {
  UvModuleModel model = shipped();
  // Keep the faint cells too, so that the open kernel reaches far under the body whatever the
  // shipped cutoff.
  model.relative_cutoff = 1e-4;
  const UvFootprint lit(model, transparent(), 0.0025);
  const UvFootprint shaded(model, epuck(), 0.0025);
  const RobotOccluder robot = epuck();
  const UvKernel& open = lit.level(UvMode::kThick);
  const UvKernel& closed = shaded.level(UvMode::kThick);
  // Every cell more than 5 mm inside the body's outline, and lit without the body, is dark with
  // it. (Nearer the edge light does get in through the 2 mm gap under the body: the outer LEDs,
  // 16 mm from the body, light up to 4 mm in.)
  int under = 0;
  for (std::size_t q = 0; q < open.size(); ++q) {
    const int i = open.column(q), j = open.row(q);
    const double far_x = std::max(std::abs(i * 0.0025), std::abs((i + 1) * 0.0025));
    const double far_y = std::max(std::abs(j * 0.0025), std::abs((j + 1) * 0.0025));
    if (std::hypot(far_x, far_y) < robot.body_radius - 0.005) {
      EXPECT_EQ(closed.irradiance_at(i, j), 0.0) << "cell (" << i << ", " << j << ")";
      ++under;
    }
  }
  EXPECT_GT(under, 50);
  EXPECT_LT(closed.floor_power(), open.floor_power());
  // Behind the robot, where nothing is in the way, the two agree.
  EXPECT_NEAR(closed.irradiance_at(-24, 0), open.irradiance_at(-24, 0),
              1e-12 * open.irradiance_at(-24, 0));
}

TEST(UvFootprint, BodyShadowEdgeIsWhereTheRayGrazesTheBodyBottom) {
  // LED 1 cm up, 5 mm behind the body (radius 35 mm, underside 2 mm up). On the centre line a
  // ray to the floor at x enters the body at x = −0.035, at height h (1 − 0.005 / (x + 0.040)),
  // so the floor is dark from x* = −0.040 + 0.005 / (1 − 0.002 / h) = −0.03375 on.
  const double h = 0.01, cell = 0.0005;
  RobotOccluder robot = epuck();
  robot.body_radius = 0.035;
  robot.body_bottom = 0.002;
  const UvModuleModel model = one_led({-0.040, 0.0, h}, 30.0, 0.005, 1e-6);
  const UvFootprint shaded(model, robot, cell);
  const UvFootprint open(model, transparent(), cell);
  const double edge = -0.040 + 0.005 / (1.0 - robot.body_bottom / h);
  const int last_lit = static_cast<int>(std::floor(edge / cell)) - 1;
  const UvKernel& k = shaded.level(UvMode::kThin);
  const UvKernel& o = open.level(UvMode::kThin);
  EXPECT_EQ(k.irradiance_at(last_lit, 0), o.irradiance_at(last_lit, 0));
  EXPECT_EQ(k.irradiance_at(last_lit + 2, 0), 0.0);
  EXPECT_GT(o.irradiance_at(last_lit + 2, 0), 0.0);
  // The cell the edge cuts is partly lit.
  const double cut = k.irradiance_at(last_lit + 1, 0);
  EXPECT_GT(cut, 0.0);
  EXPECT_LT(cut, o.irradiance_at(last_lit + 1, 0));
}

TEST(UvFootprint, WheelShadowsTheFloorAheadOfIt) {
  // A wide LED behind the left wheel, 3 mm outside its mid-plane, the body shrunk out of the
  // way: the floor ahead of the wheel and 2 mm inside its mid-plane is in its shadow (the ray
  // crosses the mid-plane 2 mm ahead of the axle, 4 mm up: inside the wheel), for a tyre and for
  // a disc alike.
  const double cell = 0.001;
  RobotOccluder robot = epuck();
  robot.body_radius = 0.001;
  robot.body_bottom = 0.045;
  const double y = 0.5 * robot.wheel_separation;
  const UvModuleModel model = one_led({-0.04, y + 0.003, 0.01}, 60.0, 0.005, 1e-4);
  const UvFootprint open(model, transparent(), cell);
  const int i = 30;                                                // x in [0.030, 0.031)
  const int j = static_cast<int>(std::floor((y - 0.002) / cell));  // y in [0.024, 0.025)
  ASSERT_EQ(j, 24);
  ASSERT_GT(open.level(UvMode::kThin).irradiance_at(i, j), 0.0);
  for (double width : {0.005, 0.0}) {
    robot.wheel_width = width;
    const UvFootprint shaded(model, robot, cell);
    EXPECT_EQ(shaded.level(UvMode::kThin).irradiance_at(i, j), 0.0) << "width " << width;
    // Beside the wheel, on the LED's side, the floor stays lit.
    EXPECT_EQ(shaded.level(UvMode::kThin).irradiance_at(i, j + 12),
              open.level(UvMode::kThin).irradiance_at(i, j + 12));
    EXPECT_GT(shaded.level(UvMode::kThin).irradiance_at(i, j + 12), 0.0);
  }
}

TEST(UvFootprint, LedInsideTheBodyIsAModelError) {
  UvModuleModel model = one_led({-0.02, 0.0, 0.01}, 30.0, 0.005);
  model.leds[0].origin = "uv.xml:7";
  try {
    UvFootprint footprint(model, epuck(), 0.0025);
    FAIL() << "no error";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("uv.xml:7: LED 1 at (-0.02, 0, 0.01) is inside the robot's body"));
  }
  // Without occlusion the same LED is legal.
  EXPECT_NO_THROW(UvFootprint(model, transparent(), 0.0025));
}

TEST(UvFootprint, RejectsAnInvalidModelOrGeometry) {
  UvModuleModel model = one_led({-0.05, 0.0, 0.01}, 30.0, 0.005);
  model.leds[0].power = -1.0;
  model.tilt_step = 0.0;
  try {
    UvFootprint footprint(model, epuck(), 0.0025);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("leds[0].power = -1: must be in [0, 1]"));
    EXPECT_THAT(e.what(), HasSubstr("tilt_step (degrees) = 0: must be in [0.01, 10]"));
  }
  EXPECT_THROW(UvFootprint(one_led({-0.05, 0.0, 0.01}, 30.0, 0.005), epuck(), 0.0),
               std::invalid_argument);
  RobotOccluder bad = epuck();
  bad.body_top = bad.body_bottom;
  EXPECT_THROW(UvFootprint(one_led({-0.05, 0.0, 0.01}, 30.0, 0.005), bad, 0.0025),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Tilt and the kernel cache

TEST(UvFootprint, NoseDownPitchRaisesTheRearLedsAndDimsTheFootprint) {
  // One LED 4 cm behind the axle, 1 cm up: pitching the nose down 3° about the wheels' contact
  // line lifts it to 10 cos 3° + 40 sin 3° = 12.1 mm, and the peak falls as 1/h² (its axis
  // turns by 3° too, which moves the peak but changes its value by well under 1 %). Half-mm
  // cells, so that cell means are peak values to 0.2 %.
  const double h0 = 0.01, pitch = 3.0 * kDegree;
  UvFootprint one(one_led({-0.04, 0.0, h0}, 30.0, 0.005, 1e-4), transparent(), 0.0005);
  const auto lifted = one.kernel(UvMode::kThin, pitch, 0.0);
  EXPECT_EQ(lifted->pitch(), pitch);
  const double h = h0 * std::cos(pitch) + 0.040 * std::sin(pitch);
  EXPECT_NEAR(lifted->peak_irradiance() / one.level(UvMode::kThin).peak_irradiance(),
              (h0 * h0) / (h * h), 0.01);
  // The module on the robot: the footprint dims (less than 1/h², the nine spots now overlap
  // more) and loses no power (nothing is occluded far behind the robot).
  UvFootprint footprint(shipped(), epuck(), 0.0025);
  const UvKernel& level = footprint.level(UvMode::kThick);
  const auto tilted = footprint.kernel(UvMode::kThick, pitch, 0.0);
  const double ratio = tilted->peak_irradiance() / level.peak_irradiance();
  EXPECT_LT(ratio, 0.9);
  EXPECT_GT(ratio, (h0 * h0) / (h * h));
  EXPECT_NEAR(tilted->floor_power(), level.floor_power(), 0.03 * level.floor_power());
}

TEST(UvFootprint, RollTurnsAboutTheLowerWheel) {
  // An LED on the right (y = −31.2 mm), 1 cm up. Rolling left side up (+4°) the robot rests on
  // its right wheel (y = −26.5 mm): the LED, 4.7 mm right of that pivot, drops only to
  // 10 cos 4° − 4.7 sin 4° = 9.65 mm. Rolling left side down, the robot rests on its left wheel,
  // 57.7 mm away, and the LED rises to 10 cos 4° + 57.7 sin 4° = 14.0 mm.
  const double h0 = 0.01, roll = 4.0 * kDegree, y = -0.0312;
  const double pivot = 0.5 * transparent().wheel_separation;
  UvFootprint one(one_led({-0.04, y, h0}, 30.0, 0.005, 1e-4), transparent(), 0.0005);
  const double level = one.level(UvMode::kThin).peak_irradiance();
  const double h_down = h0 * std::cos(roll) + (y + pivot) * std::sin(roll);
  const double h_up = h0 * std::cos(roll) + (y - pivot) * std::sin(-roll);
  EXPECT_NEAR(h_down, 0.00965, 1e-5);
  EXPECT_NEAR(h_up, 0.0140, 1e-4);
  EXPECT_NEAR(one.kernel(UvMode::kThin, 0.0, roll)->peak_irradiance() / level,
              (h0 * h0) / (h_down * h_down), 0.01);
  EXPECT_NEAR(one.kernel(UvMode::kThin, 0.0, -roll)->peak_irradiance() / level,
              (h0 * h0) / (h_up * h_up), 0.01);
}

TEST(UvFootprint, RollIsMirrorSymmetric) {
  UvFootprint footprint(shipped(), epuck(), 0.0025);
  const auto left_up = footprint.kernel(UvMode::kThick, 0.0, 4.0 * kDegree);
  const auto right_up = footprint.kernel(UvMode::kThick, 0.0, -4.0 * kDegree);
  ASSERT_NE(left_up.get(), right_up.get());
  ASSERT_EQ(left_up->size(), right_up->size());
  double differs = 0.0;
  const UvKernel& level = footprint.level(UvMode::kThick);
  for (std::size_t q = 0; q < left_up->size(); ++q) {
    const int i = left_up->column(q), j = left_up->row(q);
    // Mirror y → −y maps cell row j to row −1 − j.
    EXPECT_NEAR(left_up->irradiance(q), right_up->irradiance_at(i, -1 - j),
                1e-9 * left_up->peak_irradiance());
    differs = std::max(differs, std::abs(left_up->irradiance(q) - level.irradiance_at(i, j)));
  }
  // And roll does change the footprint: the raised side's LEDs are farther from the floor.
  EXPECT_GT(differs, 0.05 * level.peak_irradiance());
}

TEST(UvFootprint, CacheTracesEachTiltBinOnce) {
  UvModuleModel model = shipped();
  model.cache_size = 2;
  UvFootprint footprint(model, epuck(), 0.0025);
  // Tiny tilts are the level kernel itself.
  EXPECT_EQ(footprint.kernel(UvMode::kThick, 0.1 * kDegree, -0.2 * kDegree).get(),
            &footprint.level(UvMode::kThick));
  EXPECT_EQ(footprint.traces(), 0u);
  // A material tilt traces once; tilts in the same 0.5° bin get the same object.
  const auto a = footprint.kernel(UvMode::kThick, 2.0 * kDegree, 0.0);
  EXPECT_EQ(footprint.kernel(UvMode::kThick, 2.1 * kDegree, 0.2 * kDegree).get(), a.get());
  EXPECT_EQ(footprint.traces(), 1u);
  EXPECT_EQ(a->pitch(), 2.0 * kDegree);  // traced at the bin's centre, whatever asked first
  EXPECT_NE(footprint.kernel(UvMode::kThin, 2.0 * kDegree, 0.0).get(), a.get());
  EXPECT_EQ(footprint.traces(), 2u);
  // A third tilted kernel evicts the least recently used; a caller's copy stays valid.
  const auto b = footprint.kernel(UvMode::kThick, -1.0 * kDegree, 0.0);
  EXPECT_EQ(footprint.cached(), 2u);
  EXPECT_GT(a->size(), 0u);
  EXPECT_EQ(footprint.kernel(UvMode::kThick, -1.0 * kDegree, 0.0).get(), b.get());
  EXPECT_EQ(footprint.traces(), 3u);
  EXPECT_NE(footprint.kernel(UvMode::kThick, 2.0 * kDegree, 0.0).get(), a.get());  // re-traced
  EXPECT_EQ(footprint.traces(), 4u);
  // The same tilt traced directly gives the cached values.
  const UvKernel direct = footprint.trace(UvMode::kThick, -1.0 * kDegree, 0.0);
  ASSERT_EQ(direct.size(), b->size());
  for (std::size_t q = 0; q < direct.size(); ++q) EXPECT_EQ(direct.irradiance(q), b->irradiance(q));
  EXPECT_THROW(footprint.kernel(UvMode::kThick, std::nan(""), 0.0), std::invalid_argument);
  EXPECT_THROW(footprint.kernel(UvMode::kThick, 0.0, 4.0), std::invalid_argument);
}

TEST(UvFootprint, UpsideDownRobotLightsNothing) {
  UvFootprint footprint(shipped(), epuck(), 0.0025);
  EXPECT_TRUE(footprint.kernel(UvMode::kThick, 0.0, kPi)->empty());
}

// ---------------------------------------------------------------------------------------------
// Swept dose

TEST(UvDose, StationaryRobotOnTheGridGetsTheKernelTimesDt) {
  // Robot origin on a grid corner, heading +x: every kernel cell centre lands on a floor cell
  // centre, so the dose is the kernel's irradiance × dt, cell for cell.
  const double cell = 0.0025;
  const UvFootprint footprint(shipped(), epuck(), cell);
  const UvKernel& k = footprint.level(UvMode::kThick);
  const FloorGrid grid = square_floor(0.5, cell);
  UvDoseSweep sweep;
  std::vector<CellDose> doses;
  const PlanarPose pose{0.1, -0.05, 0.0};
  sweep.sweep(k, pose, pose, 0.02, grid, doses);
  EXPECT_EQ(sweep.last_samples(), 1);
  ASSERT_EQ(doses.size(), k.size());
  DoseImage image(grid);
  image.add(doses);
  for (std::size_t q = 0; q < k.size(); ++q) {
    const CellIndex c{k.column(q) + 240, k.row(q) + 180};
    EXPECT_NEAR(image.at(c), k.irradiance(q) * 0.02, 1e-6 * k.irradiance(q) * 0.02);
  }
}

TEST(UvDose, SweepConservesEnergyAndListsEachCellOnce) {
  const double cell = 0.0025;
  const UvFootprint footprint(shipped(), epuck(), cell);
  const FloorGrid grid = square_floor(0.5, cell);
  UvDoseSweep sweep;
  std::vector<CellDose> doses;
  struct Move {
    PlanarPose a, b;
    bool jump = false;  // longer than the kernel: swept in pieces, a cell may recur
  };
  for (const Move& move : {Move{{0.0, 0.0, 0.3}, {0.0023, 0.0007, 0.3}},       // straight
                           Move{{0.01, 0.02, 1.0}, {0.01, 0.02, 1.09}},        // spin
                           Move{{-0.1, 0.1, -2.0}, {-0.098, 0.101, -2.04}},    // arc
                           Move{{0.0, 0.0, 3.1}, {0.0, 0.0, -3.1}},            // across ±π
                           Move{{-0.2, -0.2, 0.7}, {0.2, 0.2, 0.7}, true}}) {  // a jump
    for (UvMode mode : {UvMode::kThin, UvMode::kThick}) {
      const UvKernel& k = footprint.level(mode);
      doses.clear();
      sweep.sweep(k, move.a, move.b, 0.02, grid, doses);
      DoseImage image(grid);
      image.add(doses);
      EXPECT_NEAR(image.energy(), k.floor_power() * 0.02, 1e-5 * k.floor_power() * 0.02);
      std::vector<std::pair<int, int>> cells;
      for (const CellDose& d : doses) {
        EXPECT_GT(d.dose, 0.0);
        cells.emplace_back(d.cell.ix, d.cell.iy);
      }
      if (move.jump) continue;
      std::sort(cells.begin(), cells.end());
      EXPECT_EQ(std::adjacent_find(cells.begin(), cells.end()), cells.end())
          << "a cell listed twice";
    }
  }
}

TEST(UvDose, SamplesAreAtMostHalfACellApart) {
  const double cell = 0.0025;
  const UvFootprint footprint(shipped(), epuck(), cell);
  const UvKernel& k = footprint.level(UvMode::kThick);
  const FloorGrid grid = square_floor(0.5, cell);
  UvDoseSweep sweep;
  std::vector<CellDose> doses;
  // 0.12 m/s for 20 ms is 2.4 mm: two samples 1.2 mm apart.
  sweep.sweep(k, {0.0, 0.0, 0.0}, {0.0024, 0.0, 0.0}, 0.02, grid, doses);
  EXPECT_EQ(sweep.last_samples(), 2);
  // Spinning in place at 0.12 m/s per wheel: 4.5 rad/s, 0.09 rad in 20 ms; the farthest kernel
  // cell (reach) sweeps an arc of 0.09 reach.
  sweep.sweep(k, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0906}, 0.02, grid, doses);
  EXPECT_EQ(sweep.last_samples(), static_cast<int>(std::ceil(0.0906 * k.reach() / (0.5 * cell))));
  // The yaw goes the short way round ±π.
  sweep.sweep(k, {0.0, 0.0, 3.1}, {0.0, 0.0, -3.1}, 0.02, grid, doses);
  const double short_way = 2.0 * kPi - 6.2;
  EXPECT_EQ(sweep.last_samples(),
            static_cast<int>(std::ceil(short_way * k.reach() / (0.5 * cell))));
}

TEST(UvDose, CellsOffTheFloorAreDropped) {
  const double cell = 0.0025;
  const UvFootprint footprint(shipped(), epuck(), cell);
  const UvKernel& k = footprint.level(UvMode::kThick);
  auto material = phormica();
  photochromic::PhotochromicField field(material, 0.0, 0.3, 0.0, 0.3, cell);
  const FloorGrid grid = FloorGrid::of(field);
  EXPECT_EQ(grid.columns, field.columns());
  EXPECT_DOUBLE_EQ(grid.x_min, 0.0);
  UvDoseSweep sweep;
  std::vector<CellDose> doses;
  // Backing into the corner: most of the footprint is off the floor.
  sweep.sweep(k, {0.05, 0.01, kPi}, {0.052, 0.01, kPi}, 0.02, grid, doses);
  ASSERT_FALSE(doses.empty());
  for (const CellDose& d : doses) ASSERT_TRUE(field.contains(d.cell));
  EXPECT_NO_THROW(field.expose(doses, 0.0, 0.02));
  DoseImage image(grid);
  image.add(doses);
  EXPECT_LT(image.energy(), 0.9 * k.floor_power() * 0.02);
  // Entirely off the floor: nothing.
  doses.clear();
  sweep.sweep(k, {2.0, 2.0, 0.0}, {2.001, 2.0, 0.0}, 0.02, grid, doses);
  EXPECT_TRUE(doses.empty());
}

TEST(UvDose, RejectsMismatchedCellsAndBadPoses) {
  const UvFootprint footprint(shipped(), epuck(), 0.0025);
  const UvKernel& k = footprint.level(UvMode::kThin);
  UvDoseSweep sweep;
  std::vector<CellDose> doses;
  EXPECT_THROW(sweep.sweep(k, {}, {}, 0.02, square_floor(0.5, 0.002), doses),
               std::invalid_argument);
  EXPECT_THROW(sweep.sweep(k, {std::nan(""), 0, 0}, {}, 0.02, square_floor(0.5, 0.0025), doses),
               std::invalid_argument);
  EXPECT_THROW(sweep.sweep(k, {}, {}, -0.02, square_floor(0.5, 0.0025), doses),
               std::invalid_argument);
  // Nothing lit, or no time: no dose.
  sweep.sweep(footprint.level(UvMode::kNone), {}, {0.001, 0, 0}, 0.02, square_floor(0.5, 0.0025),
              doses);
  sweep.sweep(k, {}, {0.001, 0, 0}, 0.0, square_floor(0.5, 0.0025), doses);
  EXPECT_TRUE(doses.empty());
}

// Mean, minimum and maximum of the dose at points half a cell apart along the line through
// the origin at `yaw`, from −reach to +reach.
struct LineDose {
  double mean = 0.0, min = 0.0, max = 0.0;
};
LineDose along(const DoseImage& image, double yaw, double reach, double step) {
  LineDose d{0.0, std::numeric_limits<double>::infinity(), 0.0};
  int n = 0;
  for (double s = -reach; s <= reach; s += step) {
    const double v = image.at_point(s * std::cos(yaw), s * std::sin(yaw));
    d.mean += v;
    d.min = std::min(d.min, v);
    d.max = std::max(d.max, v);
    ++n;
  }
  d.mean /= n;
  return d;
}

TEST(UvDose, StraightRunLeavesATrailWithoutGaps) {
  // 0.12 m/s (the RM 4.1 speed limit) in 20 ms sub-steps, heading along the grid and 23° off
  // it: the trail's centre line is lit all along, well above what the camera can see, away
  // from where the run starts and ends. Also swept a whole 100 ms control step at a time.
  const double cell = 0.0025, speed = 0.12, length = 0.6;
  const UvFootprint footprint(shipped(), epuck(), cell);
  const double visible = visible_dose(phormica());
  for (UvMode mode : {UvMode::kThin, UvMode::kThick}) {
    for (double dt : {0.02, 0.1}) {
      for (double yaw : {0.0, 0.4}) {
        const FloorGrid grid = square_floor(0.5, cell);
        DoseImage image(grid);
        int samples = 0;
        drive_straight(footprint.level(mode), speed, yaw, length, dt, grid, image, &samples);
        EXPECT_EQ(samples, dt == 0.02 ? 2 : 10);
        const LineDose line = along(image, yaw, 0.2, 0.5 * cell);
        SCOPED_TRACE("mode " + std::to_string(static_cast<int>(mode)) + " dt " +
                     std::to_string(dt) + " yaw " + std::to_string(yaw));
        EXPECT_GT(line.min, 20.0 * visible) << "a gap in the trail";
        if (yaw == 0.0) {
          // Along a row of cells: no ripple.
          EXPECT_GT(line.min, 0.99 * line.mean);
          EXPECT_LT(line.max, 1.01 * line.mean);
        } else {
          // Diagonally the line crosses cells up to 1.8 mm off the centre, where the spots of
          // the individual LEDs make the trail's cross-section vary by a few per cent.
          EXPECT_GT(line.min, 0.95 * line.mean);
          EXPECT_LT(line.max, 1.05 * line.mean);
        }
      }
    }
  }
}

// The sweep's position pass runs 8 kernel cells at a time on AVX2 and 4 on the portable path:
// the same doses, bit for bit, over random paths (turns, fast legs, a pose jump long enough to
// be cut into pieces), both kernels level and tilted, on 6 mm cells as the swarm uses them.
TEST(UvDose, SweepsAreBitIdenticalOnBothPaths) {
  struct Restore {
    ~Restore() { core::simd::allow_avx2(true); }
  } restore;
  if (!core::simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2: only the portable path runs";
  const double cell = 0.006;
  UvFootprint footprint(shipped(), epuck(), cell);
  const FloorGrid grid = square_floor(0.6, cell);
  core::RandomStream random(11, "test/uv/both-paths");
  UvDoseSweep sweep;
  std::size_t compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto kernel = footprint.kernel(trial % 2 ? UvMode::kThick : UvMode::kThin,
                                         trial % 3 == 0 ? random.uniform(-0.05, 0.05) : 0.0,
                                         trial % 5 == 0 ? random.uniform(-0.05, 0.05) : 0.0);
    std::vector<PlanarPose> path{{random.uniform(-0.4, 0.4), random.uniform(-0.4, 0.4),
                                  random.uniform(-kPi, kPi)}};
    const double reach = trial % 17 == 0 ? 0.3 : 0.015;  // now and then a jump of 30 cm
    for (int leg = 0; leg < 1 + trial % 3; ++leg) {
      const PlanarPose& p = path.back();
      path.push_back({p.x + random.uniform(-reach, reach), p.y + random.uniform(-reach, reach),
                      p.yaw + random.uniform(-0.4, 0.4)});
    }
    std::vector<CellDose> wide, portable;
    core::simd::allow_avx2(true);
    sweep.sweep_path(*kernel, path, 0.1, grid, wide);
    core::simd::allow_avx2(false);
    sweep.sweep_path(*kernel, path, 0.1, grid, portable);
    ASSERT_EQ(wide.size(), portable.size()) << "trial " << trial;
    for (std::size_t k = 0; k < wide.size(); ++k) {
      ASSERT_EQ(wide[k].cell.ix, portable[k].cell.ix) << "trial " << trial;
      ASSERT_EQ(wide[k].cell.iy, portable[k].cell.iy) << "trial " << trial;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(wide[k].dose),
                std::bit_cast<std::uint64_t>(portable[k].dose))
          << "trial " << trial << ", dose " << k;
    }
    compared += wide.size();
  }
  EXPECT_GT(compared, 20000u);
}

TEST(UvDose, TrailOnTheFloorFieldIsVisibleAllAlong) {
  // The same run through the photochromic floor: every cell on the centre line is coloured
  // above the camera's detection fraction when the run ends.
  const double cell = 0.0025, speed = 0.12, dt = 0.02, length = 0.5;
  const UvFootprint footprint(shipped(), epuck(), cell);
  const auto material = phormica();
  photochromic::PhotochromicField field(material, -0.4, 0.4, -0.4, 0.4, cell);
  const FloorGrid grid = FloorGrid::of(field);
  UvDoseSweep sweep;
  std::vector<CellDose> doses;
  const int steps = static_cast<int>(std::lround(length / (speed * dt)));
  const double yaw = -0.7;
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int k = 0; k < steps; ++k) {
    const double a = -0.5 * length + k * speed * dt, b = a + speed * dt;
    doses.clear();
    sweep.sweep(footprint.level(UvMode::kThin), {a * c, a * s, yaw}, {b * c, b * s, yaw}, dt, grid,
                doses);
    field.expose(doses, k * dt, (k + 1) * dt);
  }
  const double t_end = steps * dt;
  for (double r = -0.2; r <= 0.2; r += 0.5 * cell) {
    const auto cell_index = field.cell_at({r * c, r * s});
    ASSERT_TRUE(cell_index);
    EXPECT_TRUE(photochromic::detectable(material, field.coloured_fraction(*cell_index, t_end)))
        << "at " << r << " m along the run";
  }
}

TEST(UvDose, ThickTrailIsWiderThanThin) {
  const double cell = 0.0025, speed = 0.1, dt = 0.02;
  const UvFootprint footprint(shipped(), epuck(), cell);
  const double visible = visible_dose(phormica());
  double half_max[3] = {}, seen[3] = {}, centre[3] = {};
  for (UvMode mode : {UvMode::kThin, UvMode::kThick}) {
    const FloorGrid grid = square_floor(0.3, cell);
    DoseImage image(grid);
    drive_straight(footprint.level(mode), speed, 0.0, 0.4, dt, grid, image);
    // Across the trail at x = 0, one cell per row.
    std::vector<double> profile;
    for (int j = 0; j < grid.rows; ++j) profile.push_back(image.at({grid.columns / 2, j}));
    const double peak = *std::max_element(profile.begin(), profile.end());
    const int m = static_cast<int>(mode);
    centre[m] = image.at_point(0.0, 0.0);
    half_max[m] = width_above(profile, cell, 0.5 * peak);
    seen[m] = width_above(profile, cell, visible);
  }
  std::cout << "one pass at 0.1 m/s: thin trail FWHM " << half_max[1] * 1e3 << " mm, visible "
            << seen[1] * 1e3 << " mm, centre dose " << centre[1] << " J/m^2; thick FWHM "
            << half_max[2] * 1e3 << " mm, visible " << seen[2] * 1e3 << " mm, centre dose "
            << centre[2] << " J/m^2 (visible above " << visible << " J/m^2)\n";
  EXPECT_GT(half_max[2], 2.0 * half_max[1]);
  EXPECT_GT(seen[2], seen[1] + 0.03);
  // Nine LEDs 7.8 mm apart span 62 mm: the thick trail's half-maximum width is about that span
  // plus a spot; three span 16 mm.
  EXPECT_GT(half_max[2], 0.060);
  EXPECT_LT(half_max[2], 0.080);
  EXPECT_GT(half_max[1], 0.016);
  EXPECT_LT(half_max[1], 0.035);
}

TEST(UvDose, ShippedModuleMatchesThePhormicaTrailPrior) {
  // models/floor/phormica.xml assumes a thick trail laid at 0.1 m/s gets 20 W/m^2 for 0.3 s,
  // 6 J/m^2; uv-ring.xml's power is chosen for that dose on the trail's centre line.
  const double cell = 0.0025;
  const UvFootprint footprint(shipped(), epuck(), cell);
  const FloorGrid grid = square_floor(0.3, cell);
  DoseImage image(grid);
  drive_straight(footprint.level(UvMode::kThick), 0.1, 0.0, 0.4, 0.02, grid, image);
  // Centre line y = 0 lies on a cell boundary: average the two rows beside it.
  const double dose = 0.5 * (image.at_point(0.0, 0.001) + image.at_point(0.0, -0.001));
  EXPECT_NEAR(dose, 6.0, 0.3);
  // The thin trail's centre gets about as much (the three central LEDs dominate it).
  DoseImage thin(grid);
  drive_straight(footprint.level(UvMode::kThin), 0.1, 0.0, 0.4, 0.02, grid, thin);
  EXPECT_NEAR(0.5 * (thin.at_point(0.0, 0.001) + thin.at_point(0.0, -0.001)), dose, 0.1 * dose);
}

// ---------------------------------------------------------------------------------------------
// Model file

std::vector<std::string> valid_lines() {
  return {
      R"(<?xml version="1.0"?>)",                                                  // 1
      R"(<uv_module name="test">)",                                                // 2
      R"(  <driver pwm="200"/>)",                                                  // 3
      R"(  <leds z="0.01" half_angle="30" power="0.006">)",                        // 4
      R"(    <led id="2" x="-0.04" y="0.0078"/>)",                                 // 5
      R"(    <led id="1" x="-0.04" y="0.0"/>)",                                    // 6
      R"(    <led id="3" x="-0.04" y="-0.0078" z="0.012" axis="0.1 0 -1"/>)",      // 7
      R"(  </leds>)",                                                              // 8
      R"(  <thin leds="1"/>)",                                                     // 9
      R"(  <thick leds="1 2 3"/>)",                                                // 10
      R"(  <footprint supersampling="4" relative_cutoff="1e-4" tilt_step="0.5")",  // 11
      R"(             max_radius="0.2" cache_size="64"/>)",                        // 12
      R"(</uv_module>)",                                                           // 13
  };
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

std::string load_error(const std::string& text) {
  try {
    load_uv_module_model(core::ModelDocument::parse(text, "bad.xml"));
  } catch (const core::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(UvModuleFile, LoadsTheShippedFile) {
  const UvModuleModel m = shipped();
  EXPECT_EQ(m.name, "uv-ring");
  EXPECT_TRUE(m.validate().empty());
  ASSERT_EQ(m.leds.size(), 9u);
  // Numbered 8 6 4 2 1 3 5 7 9 from left (+y) to right, in one row across the rear.
  const int order[] = {8, 6, 4, 2, 1, 3, 5, 7, 9};
  for (int k = 0; k < 9; ++k) {
    EXPECT_EQ(m.leds[k].id, order[k]);
    EXPECT_EQ(m.leds[k].position.x(), -0.040);
    if (k > 0) {
      EXPECT_LT(m.leds[k].position.y(), m.leds[k - 1].position.y());
    }
    EXPECT_EQ(m.leds[k].axis, Eigen::Vector3d(0, 0, -1));
    EXPECT_NEAR(m.leds[k].half_angle, 30.0 * kDegree, 1e-15);
  }
  EXPECT_EQ(m.led(8)->position.y(), 0.0312);  // the original simulator's outer virtual LEDs
  EXPECT_EQ(m.led(9)->position.y(), -0.0312);
  EXPECT_EQ(m.led(1)->position.y(), 0.0);
  EXPECT_EQ(m.thin, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(m.thick.size(), 9u);
  EXPECT_EQ(m.pwm, 200);
  EXPECT_NEAR(m.radiant_power(*m.led(1)), m.led(1)->power * 200.0 / 255.0, 1e-18);
  EXPECT_NEAR(m.tilt_step, 0.5 * kDegree, 1e-15);
}

TEST(UvModuleFile, DefaultsComeFromLedsAndEachLedMayOverride) {
  const UvModuleModel m =
      load_uv_module_model(core::ModelDocument::parse(join(valid_lines()), "ok"));
  EXPECT_EQ(m.led(1)->position.z(), 0.01);
  EXPECT_EQ(m.led(3)->position.z(), 0.012);
  EXPECT_EQ(m.led(1)->axis, Eigen::Vector3d(0, 0, -1));
  EXPECT_NEAR(m.led(3)->axis.norm(), 1.0, 1e-15);
  EXPECT_GT(m.led(3)->axis.x(), 0.0);
  EXPECT_EQ(m.led(2)->origin, "ok:5");
  EXPECT_EQ(m.thick, (std::vector<int>{1, 2, 3}));
}

TEST(UvModuleFile, NegativePowerNamesFileAndLine) {
  auto lines = valid_lines();
  lines[5] = R"(    <led id="1" x="-0.04" y="0.0" power="-0.001"/>)";
  EXPECT_THAT(load_error(join(lines)),
              HasSubstr("bad.xml:6: <led> attribute 'power' = '-0.001': must be in [0, 1]"));
}

TEST(UvModuleFile, HalfAngleMustBeInsideZeroToNinety) {
  auto lines = valid_lines();
  lines[3] = R"(  <leds z="0.01" half_angle="90" power="0.006">)";
  lines[6] = R"(    <led id="3" x="-0.04" y="-0.0078" half_angle="0"/>)";
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error,
              HasSubstr("bad.xml:4: <leds> attribute 'half_angle' = '90': must be in [0.1, 89]"));
  EXPECT_THAT(error,
              HasSubstr("bad.xml:7: <led> attribute 'half_angle' = '0': must be in [0.1, 89]"));
}

TEST(UvModuleFile, BadValuesAreAllReported) {
  auto lines = valid_lines();
  lines[2] = R"(  <driver pwm="300"/>)";
  lines[4] = R"(    <led id="2" x="-0.04" y="0.0078" z="-0.01"/>)";
  lines[6] = R"(    <led id="2" x="-0.04" y="-0.0078" axis="0 0 1"/>)";
  lines[8] = R"(  <thin leds="1 7"/>)";
  lines[9] = R"(  <thick leds="1 1"/>)";
  lines[10] = R"(  <footprint supersampling="0" relative_cutoff="1" tilt_step="0.5")";
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error, HasSubstr("bad.xml:3: <driver> attribute 'pwm' = '300': must be in [0, 255]"));
  EXPECT_THAT(error, HasSubstr("bad.xml:5: <led> attribute 'z' = '-0.01': must be in (0, 0.2]"));
  EXPECT_THAT(error, HasSubstr("bad.xml:7: <led> attribute 'id' = '2': repeats the id of the "
                               "LED at bad.xml:5"));
  EXPECT_THAT(error, HasSubstr("bad.xml:7: <led> attribute 'axis' = '0 0 1': must point below "
                               "the horizon"));
  EXPECT_THAT(error, HasSubstr("bad.xml:9: <thin> attribute 'leds' = '1 7': LED 7 is not "
                               "defined in <leds>"));
  EXPECT_THAT(error, HasSubstr("bad.xml:10: <thick> attribute 'leds' = '1 1': LED 1 is listed "
                               "twice"));
  EXPECT_THAT(error, HasSubstr("bad.xml:11: <footprint> attribute 'supersampling' = '0': must "
                               "be in [1, 32]"));
  EXPECT_THAT(error, HasSubstr("bad.xml:11: <footprint> attribute 'relative_cutoff' = '1': must "
                               "be in (0, 1)"));
}

TEST(UvModuleFile, UnknownElementAndAttributeNameFileAndLine) {
  auto lines = valid_lines();
  lines[5] = R"(    <led id="1" x="-0.04" y="0.0" colour="uv"/>)";
  lines.insert(lines.begin() + 8, R"(  <lens angle="10"/>)");
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error, HasSubstr("bad.xml:6: <led> has unknown attribute 'colour'"));
  EXPECT_THAT(error, HasSubstr("bad.xml:9: unknown element <lens> inside <uv_module>"));
}

TEST(UvModuleFile, MissingPartsAndWrongRoot) {
  auto lines = valid_lines();
  lines[3] = R"(  <leds z="0.01" power="0.006">)";      // no half_angle for LEDs 1-3
  lines.erase(lines.begin() + 10, lines.begin() + 12);  // no <footprint>
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error, HasSubstr("bad.xml:5: <led> is missing required attribute 'half_angle'"));
  EXPECT_THAT(error, HasSubstr("bad.xml:2: <uv_module> is missing required element <footprint>"));
  lines = valid_lines();
  lines[1] = R"(<uv name="test">)";
  lines[12] = R"(</uv>)";
  EXPECT_THAT(load_error(join(lines)), HasSubstr("bad.xml:2: root element is <uv>, expected "
                                                 "<uv_module>"));
}

TEST(UvModuleFile, OverrideErrorsSayTheyCameFromTheCommandLine) {
  auto doc = core::ModelDocument::load_file(kModels / "optics" / "uv-ring.xml");
  ASSERT_TRUE(doc.apply_override("uv_module.leds.led[4].power", "-1"));
  try {
    load_uv_module_model(doc);
    FAIL() << "no error";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("uv-ring.xml:"));
    EXPECT_THAT(e.what(), HasSubstr("(from --set uv_module.leds.led[4].power): must be in [0, 1]"));
  }
  // A valid override takes effect for that LED only (led[4] is LED 1, the centre).
  auto ok = core::ModelDocument::load_file(kModels / "optics" / "uv-ring.xml");
  ASSERT_TRUE(ok.apply_override("uv_module.leds.led[4].power", "0.01"));
  const UvModuleModel m = load_uv_module_model(ok);
  EXPECT_EQ(m.led(1)->power, 0.01);
  EXPECT_EQ(m.led(2)->power, shipped().led(2)->power);
}

}  // namespace
}  // namespace habanero::optics
