// Tests of the photochromic floor: exact kinetics against closed forms and an independent matrix
// exponential, lazy against eager updating, the physical behaviour the material must show
// (saturation, bi-exponential fading, Arrhenius, fatigue, the 50 s trail), sparse storage, and the
// material loader's error messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/model.h"
#include "core/random.h"
#include "core/simd.h"
#include "photochromic/field.h"
#include "photochromic/kinetics.h"
#include "photochromic/material.h"

namespace habanero::photochromic {
namespace {

using ::testing::HasSubstr;

// A material written in code with the shipped prior's values, so kinetics tests do not depend
// on the model file.
PhotochromicMaterial test_material() {
  PhotochromicMaterial m;
  m.name = "test";
  m.colouring_per_irradiance = 0.5;
  m.fast_share = 0.6;
  m.fast_fading_rate = 0.2;
  m.slow_fading_rate = 0.042;
  m.white_reflectance = {0.85, 0.85, 0.85};
  m.coloured_density = {0.08, 0.5, 0.12};
  m.detection_green_drop = 0.10;
  return m;
}

PhotochromicField small_field(const PhotochromicMaterial& m) {
  return PhotochromicField(m, 0.0, 1.0, 0.0, 1.0, 0.002);
}

double relative_error(double value, double expected) {
  return std::abs(value - expected) / std::max(std::abs(expected), 1e-300);
}

// One lit or dark interval of a piecewise-constant UV schedule.
struct Segment {
  double irradiance;  // W/m^2
  double duration;    // s
};

// The closed forms of docs/sources.md §3, coded independently of kinetics.h: under UV
// x <- x_pss + (x - x_pss) e^{-(k_uv + k) dt}, in the dark x <- x e^{-k dt}.
class ClosedForm {
 public:
  explicit ClosedForm(const PhotochromicMaterial& m) : m_(m) {}
  void apply(double irradiance, double dt) {
    const double k_uv = m_.colouring_per_irradiance * irradiance;
    for (int p = 0; p < kPopulations; ++p) {
      const auto pop = static_cast<Population>(p);
      const double k = m_.fading_rate(pop);
      if (k_uv == 0) {
        x_[p] *= std::exp(-k * dt);
      } else {
        const double pss = m_.share(pop) * k_uv / (k_uv + k);
        x_[p] = pss + (x_[p] - pss) * std::exp(-(k_uv + k) * dt);
      }
    }
  }
  double total() const { return x_[0] + x_[1]; }
  double population(int p) const { return x_[p]; }

 private:
  PhotochromicMaterial m_;
  double x_[kPopulations] = {0.0, 0.0};
};

// Reference with fatigue: the linear system d[x, c]/dt = M [x, c] integrated with Eigen's
// matrix exponential (Padé, scaling and squaring), independent of the Putzer form in kinetics.h.
PopulationState matrix_exponential_step(PopulationState s, double k_uv, double k, double beta,
                                        double dt) {
  Eigen::Matrix2d m;
  m << -(k_uv + k), k_uv, beta * k_uv, -beta * k_uv;
  const Eigen::Matrix2d e = (m * dt).exp();
  const Eigen::Vector2d y = e * Eigen::Vector2d(s.coloured, s.colourable);
  return {y[0], y[1]};
}

// ------------------------------------------------------------------------------------------
// Kinetics

TEST(PhotochromicKinetics, FieldEqualsClosedFormOverOnOffCycles) {
  const auto m = test_material();
  auto field = small_field(m);
  ClosedForm reference(m);
  const CellIndex cell{10, 20};
  // Thick-trail pass, a lingering robot, a strong lamp, faint light: each followed by darkness.
  const std::vector<Segment> schedule = {{20, 0.3}, {0, 5},   {5, 2}, {0, 30},   {50, 10},
                                         {0, 60},   {0.5, 4}, {0, 1}, {20, 0.3}, {0, 120}};
  double t = 3.0;
  for (const auto& s : schedule) {
    if (s.irradiance > 0) {
      field.expose(cell, s.irradiance, t, t + s.duration);
      reference.apply(s.irradiance, s.duration);
      t += s.duration;
      ASSERT_LT(relative_error(field.coloured_fraction(cell, t), reference.total()), 1e-9)
          << "end of exposure at t = " << t;
      continue;
    }
    // Read lazily at several times inside the dark interval.
    ClosedForm dark = reference;
    double elapsed = 0.0;
    for (int k = 1; k <= 5; ++k) {
      const double dt = s.duration / 5;
      dark.apply(0.0, dt);
      elapsed += dt;
      const auto parts = field.population_fractions(cell, t + elapsed);
      for (int p = 0; p < kPopulations; ++p) {
        ASSERT_LT(relative_error(parts[p], dark.population(p)), 1e-9)
            << "population " << p << " at t = " << t + elapsed;
      }
      ASSERT_LT(relative_error(field.coloured_fraction(cell, t + elapsed), dark.total()), 1e-9);
    }
    reference.apply(0.0, s.duration);
    t += s.duration;
  }
}

TEST(PhotochromicKinetics, PopulationStepMatchesMatrixExponential) {
  struct Case {
    double k_uv, k, beta, dt;
  };
  const std::vector<Case> cases = {{10.0, 0.2, 0.0, 0.3},   {10.0, 0.042, 1e-2, 5.0},
                                   {10.0, 0.2, 1e-6, 0.02}, {1e-3, 0.2, 0.5, 3.0},
                                   {0.0, 0.042, 0.1, 40.0}, {100.0, 0.2, 1.0, 1.0},
                                   {10.0, 0.2, 1e-9, 1e-6}, {0.25, 0.042, 0.03, 12.0}};
  for (const auto& c : cases) {
    const PopulationState start{0.13, 0.37};
    const auto exact = evolve_population(start, c.k_uv, c.k, c.beta, c.dt);
    const auto expected = matrix_exponential_step(start, c.k_uv, c.k, c.beta, c.dt);
    EXPECT_LT(relative_error(exact.coloured, expected.coloured), 1e-9)
        << "k_uv " << c.k_uv << " beta " << c.beta << " dt " << c.dt;
    EXPECT_LT(relative_error(exact.colourable, expected.colourable), 1e-9)
        << "k_uv " << c.k_uv << " beta " << c.beta << " dt " << c.dt;
  }
}

TEST(PhotochromicKinetics, TinyDoseKeepsFullRelativePrecision) {
  // First-order response x = share k_uv dt for a dose far below anything visible: the expm1 form
  // must not lose it to cancellation.
  const PopulationState fresh{0.0, 0.4};
  const double k_uv = 1e-6, k = 0.042, dt = 1e-4;
  const auto s = evolve_population(fresh, k_uv, k, 0.0, dt);
  const double a = k_uv + k;
  const double expected = 0.4 * k_uv / a * (1 - std::exp(-a * dt));  // ~ 4e-11
  EXPECT_LT(relative_error(s.coloured, 0.4 * k_uv * dt), 1e-5);
  EXPECT_LT(relative_error(s.coloured, expected), 1e-6);  // the reference itself cancels
}

TEST(PhotochromicKinetics, LazyAndEagerUpdatingAgree) {
  const auto m = test_material();
  auto lazy = small_field(m);
  auto eager = small_field(m);
  const double substep = 0.02;
  const CellIndex a{1, 1}, b{2, 1}, c{300, 400};
  std::vector<CellIndex> cells = {a, b, c};
  for (int step = 0; step < 6000; ++step) {  // 120 s of sub-steps
    const double t0 = step * substep, t1 = (step + 1) * substep;
    // a: lit for 0.3 s twice; b: dim light for 10 s; c: bursts every 25 s.
    if ((t0 >= 1.0 && t1 <= 1.3 + 1e-12) || (t0 >= 40.0 && t1 <= 40.3 + 1e-12)) {
      lazy.expose(a, 20.0, t0, t1);
      eager.expose(a, 20.0, t0, t1);
    }
    if (t0 >= 5.0 && t1 <= 15.0 + 1e-12) {
      lazy.expose(b, 2.0, t0, t1);
      eager.expose(b, 2.0, t0, t1);
    }
    if (step % 1250 == 0) {
      lazy.expose(c, 60.0, t0, t1);
      eager.expose(c, 60.0, t0, t1);
    }
    eager.settle(t1);
    if (step % 7 == 0) {
      for (const auto& cell : cells) {
        const double x_lazy = lazy.coloured_fraction(cell, t1);
        const double x_eager = eager.coloured_fraction(cell, t1);
        if (x_eager == 0) {
          ASSERT_EQ(x_lazy, 0.0);
        } else {
          ASSERT_LT(relative_error(x_lazy, x_eager), 1e-12) << "t = " << t1;
        }
      }
    }
  }
  EXPECT_EQ(lazy.touched_cells(), 3u);
  EXPECT_GT(lazy.coloured_fraction(a, 120.0), 0.0);
}

TEST(PhotochromicKinetics, LongExposureReachesPhotostationaryState) {
  const auto m = test_material();
  auto field = small_field(m);
  const CellIndex cell{5, 5};
  const double irradiance = 20.0;
  field.expose(cell, irradiance, 0.0, 30.0);  // 300 time constants of the lit system
  const double k_uv = m.colouring_per_irradiance * irradiance;
  const auto parts = field.population_fractions(cell, 30.0);
  EXPECT_LT(relative_error(parts[0], 0.6 * k_uv / (k_uv + 0.2)), 1e-12);
  EXPECT_LT(relative_error(parts[1], 0.4 * k_uv / (k_uv + 0.042)), 1e-12);
  // Further exposure changes nothing: it is a fixed point.
  const double x = field.coloured_fraction(cell, 30.0);
  field.expose(cell, irradiance, 30.0, 31.0);
  EXPECT_LT(relative_error(field.coloured_fraction(cell, 31.0), x), 1e-13);
  // Very strong UV colours essentially all the pigment.
  const CellIndex bright{6, 5};
  field.expose(bright, 1e5, 0.0, 1.0);
  EXPECT_NEAR(field.coloured_fraction(bright, 1.0), 1.0, 1e-4);
  EXPECT_LE(field.coloured_fraction(bright, 1.0), 1.0);
}

// Least-squares slope and intercept of ln y against t.
std::pair<double, double> fit_log_line(const std::vector<double>& t, const std::vector<double>& y) {
  double st = 0, sl = 0, stt = 0, stl = 0;
  const double n = static_cast<double>(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double l = std::log(y[i]);
    st += t[i];
    sl += l;
    stt += t[i] * t[i];
    stl += t[i] * l;
  }
  const double slope = (n * stl - st * sl) / (n * stt - st * st);
  return {slope, (sl - slope * st) / n};
}

TEST(PhotochromicKinetics, FadingIsBiExponentialWithTheMaterialRates) {
  const auto m = test_material();
  auto field = small_field(m);
  const CellIndex cell{7, 7};
  field.expose(cell, 20.0, 0.0, 30.0);
  const double t_off = 30.0;
  // Late times: the fast population is gone (e^{-0.2 * 150} ~ 1e-13), ln x is a line of slope
  // -k_slow.
  std::vector<double> t_late, x_late;
  for (double s = 150; s <= 300; s += 5) {
    t_late.push_back(s);
    x_late.push_back(field.coloured_fraction(cell, t_off + s));
  }
  const auto [slope_slow, intercept_slow] = fit_log_line(t_late, x_late);
  EXPECT_LT(relative_error(-slope_slow, m.slow_fading_rate), 1e-6);
  const double k_uv = 10.0;
  EXPECT_LT(relative_error(std::exp(intercept_slow), 0.4 * k_uv / (k_uv + 0.042)), 1e-6);
  // Early times: what the slow part does not explain decays at k_fast.
  std::vector<double> t_early, r_early;
  for (double s = 0; s <= 20; s += 1) {
    t_early.push_back(s);
    r_early.push_back(field.coloured_fraction(cell, t_off + s) -
                      std::exp(intercept_slow + slope_slow * s));
  }
  const auto [slope_fast, intercept_fast] = fit_log_line(t_early, r_early);
  EXPECT_LT(relative_error(-slope_fast, m.fast_fading_rate), 1e-6);
  EXPECT_LT(relative_error(std::exp(intercept_fast), 0.6 * k_uv / (k_uv + 0.2)), 1e-6);
}

// ------------------------------------------------------------------------------------------
// Temperature and fatigue

TEST(PhotochromicTemperature, ArrheniusRoughlyTriplesRatePerTenKelvin) {
  const double factor = arrhenius_factor(80e3, 298.15, 308.15);
  EXPECT_GT(factor, 2.5);
  EXPECT_LT(factor, 3.5);
  EXPECT_NEAR(factor, 2.85, 0.01);
  EXPECT_DOUBLE_EQ(arrhenius_factor(80e3, 298.15, 298.15), 1.0);
  EXPECT_LT(arrhenius_factor(66e3, 298.15, 288.15), 1.0);  // colder fades slower

  auto m = test_material();
  EXPECT_EQ(m.fading_rate(Population::kSlow, 308.15), m.slow_fading_rate);  // disabled
  m.arrhenius = true;
  m.fast_activation_energy = 70e3;
  m.slow_activation_energy = 80e3;
  m.reference_temperature = 298.15;
  m.temperature = 308.15;
  EXPECT_LT(relative_error(m.fading_rate(Population::kSlow), 0.042 * factor), 1e-14);
  // The field fades at the warm rate: x(t + 10) / x(t) of a slow-only late tail.
  auto field = small_field(m);
  field.expose({3, 3}, 20.0, 0.0, 30.0);
  const double ratio =
      field.coloured_fraction({3, 3}, 140.0) / field.coloured_fraction({3, 3}, 130.0);
  EXPECT_LT(relative_error(ratio, std::exp(-10 * 0.042 * factor)), 1e-6);
}

TEST(PhotochromicTemperature, TemperatureChangeSplitsTheDecayExactly) {
  auto m = test_material();
  m.arrhenius = true;
  m.fast_activation_energy = 80e3;
  m.slow_activation_energy = 80e3;
  auto field = small_field(m);
  const CellIndex cell{4, 4};
  field.expose(cell, 20.0, 0.0, 0.3);
  const auto x0 = field.population_fractions(cell, 0.3);
  field.set_temperature(308.15, 10.3);
  EXPECT_EQ(field.temperature(), 308.15);
  const double f = arrhenius_factor(80e3, 298.15, 308.15);
  const auto x = field.population_fractions(cell, 30.3);
  EXPECT_LT(relative_error(x[0], x0[0] * std::exp(-0.2 * 10 - 0.2 * f * 20)), 1e-12);
  EXPECT_LT(relative_error(x[1], x0[1] * std::exp(-0.042 * 10 - 0.042 * f * 20)), 1e-12);
  auto plain = small_field(test_material());
  EXPECT_THROW(plain.set_temperature(300.0, 1.0), std::invalid_argument);
}

TEST(PhotochromicFatigue, RepeatedCyclesReduceReachableColour) {
  auto m = test_material();
  m.fatigue_per_conversion = 0.01;
  auto field = small_field(m);
  auto fresh_field = small_field(test_material());
  const CellIndex cell{9, 9};
  const double irradiance = 20.0, on = 5.0, off = 100.0;
  const double k_uv = m.colouring_per_irradiance * irradiance;
  PopulationState ref[kPopulations] = {{0.0, 0.6}, {0.0, 0.4}};
  double t = 0.0, previous_peak = 1.0, first_peak = 0.0;
  for (int cycle = 0; cycle < 20; ++cycle) {
    field.expose(cell, irradiance, t, t + on);
    fresh_field.expose(cell, irradiance, t, t + on);
    for (int p = 0; p < kPopulations; ++p) {
      const double k = m.fading_rate(static_cast<Population>(p));
      ref[p] = matrix_exponential_step(ref[p], k_uv, k, m.fatigue_per_conversion, on);
    }
    t += on;
    const double peak = field.coloured_fraction(cell, t);
    EXPECT_LT(relative_error(peak, ref[0].coloured + ref[1].coloured), 1e-9) << "cycle " << cycle;
    EXPECT_LT(peak, previous_peak) << "cycle " << cycle;
    if (cycle == 0) first_peak = peak;
    previous_peak = peak;
    for (int p = 0; p < kPopulations; ++p) {
      const double k = m.fading_rate(static_cast<Population>(p));
      ref[p] = matrix_exponential_step(ref[p], 0.0, k, m.fatigue_per_conversion, off);
    }
    t += off;
  }
  // Fatigue only removes pigment: what is left matches the reference, and the peaks fell with it.
  const double colourable = field.colourable_fraction(cell);
  EXPECT_LT(relative_error(colourable, ref[0].colourable + ref[1].colourable), 1e-9);
  EXPECT_LT(colourable, 0.9);
  EXPECT_LT(previous_peak, 0.9 * first_peak);
  // Without fatigue every 5 s exposure reaches the same photostationary colour and loses nothing.
  EXPECT_EQ(fresh_field.colourable_fraction(cell), 1.0);
  const double pss = 0.6 * k_uv / (k_uv + 0.2) + 0.4 * k_uv / (k_uv + 0.042);
  EXPECT_LT(relative_error(fresh_field.coloured_fraction(cell, t - off), pss), 1e-12);
  EXPECT_LT(relative_error(first_peak, pss), 0.02);
}

// ------------------------------------------------------------------------------------------
// Field: storage, batches, time order, geometry

TEST(PhotochromicField, MemoryGrowsWithTouchedCellsNotArea) {
  const auto m = test_material();
  PhotochromicField big(m, -10.0, 10.0, -10.0, 10.0, 0.002);  // 20 m x 20 m, 1e8 cells
  EXPECT_EQ(big.columns(), 10000);
  EXPECT_EQ(big.rows(), 10000);
  const std::size_t empty_bytes = big.storage_bytes();
  EXPECT_LT(empty_bytes, 4096u);

  core::RandomStream random(7, "test/photochromic/memory");
  std::set<std::pair<int, int>> chosen;
  while (chosen.size() < 1000) {
    chosen.emplace(static_cast<int>(random.below(10000)), static_cast<int>(random.below(10000)));
  }
  for (const auto& [ix, iy] : chosen) big.expose({ix, iy}, 20.0, 0.0, 0.3);
  EXPECT_EQ(big.touched_cells(), 1000u);
  // Scattered cells cost one block each: about 2.6 kB, against 4 GB for a dense grid.
  EXPECT_LT(big.storage_bytes(), 1000u * 4096u);

  // A trail (a compact patch of 1000 cells) shares blocks, and costs the same in a field of any
  // size.
  PhotochromicField arena(m, 0.0, 2.0, 0.0, 2.0, 0.002);
  PhotochromicField huge(m, 0.0, 20.0, 0.0, 20.0, 0.002);
  for (int ix = 0; ix < 50; ++ix) {
    for (int iy = 0; iy < 20; ++iy) {
      arena.expose({400 + ix, 300 + iy}, 20.0, 0.0, 0.3);
      huge.expose({400 + ix, 300 + iy}, 20.0, 0.0, 0.3);
    }
  }
  EXPECT_EQ(arena.touched_cells(), 1000u);
  EXPECT_EQ(huge.touched_cells(), 1000u);
  EXPECT_LT(arena.storage_bytes(), 150u * 1024u);
  EXPECT_EQ(arena.storage_bytes(), huge.storage_bytes());
}

// ------------------------------------------------------------------------------------------
// Field: releasing cells that have faded back to white

// The age from which a cell is released: max_p ln(share_p / w) / k_p.
double expected_release_age(const PhotochromicMaterial& m, double w) {
  return std::max(std::log(m.fast_share / w) / m.fast_fading_rate,
                  std::log((1.0 - m.fast_share) / w) / m.slow_fading_rate);
}

TEST(PhotochromicField, ReleasesACellOnceItHasFadedToTheWhiteFraction) {
  const auto m = test_material();
  auto field = small_field(m);
  field.set_release(1e-6, 10.0);
  const double age = expected_release_age(m, 1e-6);
  EXPECT_NEAR(field.release_age(), age, 1e-9);
  EXPECT_NEAR(age, 307.0, 0.5);  // the slow population: ln(0.4e6) / 0.042
  const CellIndex lit{10, 20};
  const CellIndex faint{11, 20};  // a tiny dose: below the white fraction at once, kept anyway
  const CellDose doses[] = {{lit, 20.0 * 2.0}, {faint, 1e-9}};
  field.expose(doses, 0.0, 2.0);  // saturating: x = 0.98 of the photostationary state
  EXPECT_TRUE(field.release_faded(2.0).empty());
  // Passes come at most every 10 s: one at 2 + age would be too early (its age is not reached),
  // the next one due is the first at or after 2 + age that is 10 s after the last pass.
  double t = 2.0;
  double released_at = -1.0;
  std::vector<CellIndex> released;
  for (; t < 2.0 + age + 20.0; t += 0.1) {
    const auto r = field.release_faded(t);
    if (!r.empty()) {
      released.assign(r.begin(), r.end());
      released_at = t;
      break;
    }
    // While stored, its reading is the exact fading one.
    ASSERT_TRUE(field.touched(lit));
  }
  ASSERT_EQ(released.size(), 2u);
  EXPECT_EQ(released[0], lit);
  EXPECT_EQ(released[1], faint);
  EXPECT_GE(released_at, 2.0 + age);
  EXPECT_LT(released_at, 2.0 + age + 10.0 + 0.1 + 1e-9);
  EXPECT_FALSE(field.touched(lit));
  EXPECT_EQ(field.touched_cells(), 0u);
  EXPECT_EQ(field.released_cells(), 2u);
  EXPECT_EQ(field.coloured_fraction(lit, released_at), 0.0);
  // What it read just before: at most the white fraction in each population.
  auto kept = small_field(m);
  kept.expose(doses, 0.0, 2.0);
  const auto before = kept.population_fractions(lit, released_at);
  EXPECT_LE(before[0], 1e-6);
  EXPECT_LE(before[1], 1e-6);
  EXPECT_GT(before[1], 0.1e-6);  // and not far below it: the bound is tight for a saturated cell
}

TEST(PhotochromicField, AReleasedCellIsLitAgainAsAFreshOne) {
  const auto m = test_material();
  auto field = small_field(m);
  field.set_release(1e-6, 10.0);
  const CellIndex cell{100, 100};
  const CellDose first[] = {{cell, 6.0}};
  field.expose(first, 0.0, 0.3);
  ASSERT_EQ(field.release_faded(400.0).size(), 1u);
  // Lit again at 500 s, and a neighbour in the same block: both as in a field never lit.
  auto fresh = small_field(m);
  const CellDose again[] = {{cell, 6.0}, {{101, 100}, 3.0}};
  field.expose(again, 500.0, 500.3);
  fresh.expose(again, 500.0, 500.3);
  for (const auto c : {cell, CellIndex{101, 100}}) {
    EXPECT_EQ(field.population_fractions(c, 510.0), fresh.population_fractions(c, 510.0));
    EXPECT_EQ(field.colourable_fraction(c), fresh.colourable_fraction(c));
  }
  EXPECT_EQ(field.touched_cells(), 2u);
}

TEST(PhotochromicField, ReleaseKeepsFatiguedCellsAndCanBeOff) {
  auto m = test_material();
  m.fatigue_per_conversion = 0.01;
  auto fatigued = small_field(m);
  fatigued.set_release(1e-6, 10.0);
  const CellDose dose[] = {{{5, 5}, 6.0}};
  fatigued.expose(dose, 0.0, 0.3);
  EXPECT_TRUE(fatigued.release_faded(2000.0).empty());  // forgetting would undo the fatigue
  EXPECT_TRUE(fatigued.touched({5, 5}));

  auto off = small_field(test_material());
  off.expose(dose, 0.0, 0.3);
  EXPECT_TRUE(off.release_faded(2000.0).empty());  // the default: nothing is released
  EXPECT_EQ(off.release_age(), std::numeric_limits<double>::infinity());
  EXPECT_THROW(off.set_release(-1e-6, 10.0), std::invalid_argument);
  EXPECT_THROW(off.set_release(0.02, 10.0), std::invalid_argument);
  EXPECT_THROW(off.set_release(1e-6, 0.0), std::invalid_argument);
  EXPECT_THROW(off.set_release(1e-6, std::nan("")), std::invalid_argument);
}

// A spot laying a straight trail across a 20 m floor for an hour, one 0.1 s batch at a time:
// without release the field keeps every cell ever lit; with it, only those lit in the last
// release age + interval, and blocks freed by faded cells are reused, so storage stops growing.
TEST(PhotochromicField, StorageStaysBoundedUnderConstantLaying) {
  const auto m = test_material();
  PhotochromicField released(m, -10.0, 10.0, -10.0, 10.0, 0.006);
  PhotochromicField kept(m, -10.0, 10.0, -10.0, 10.0, 0.006);
  released.set_release(1e-6, 10.0);
  const double window = released.release_age() + 10.0;
  std::vector<CellDose> doses;
  std::size_t peak_cells = 0, peak_bytes = 0, bytes_at_window = 0;
  const int steps = 36000;
  for (int k = 0; k < steps; ++k) {
    // 1 cm per step (0.1 m/s), a 6-cell-wide trail, back and forth over 2 km of rows.
    const int along = (k * 10 / 6) % 3000;
    const int row = (k * 10 / 6) / 3000 * 8;
    doses.clear();
    for (int w = 0; w < 6; ++w) doses.push_back({{200 + along, 200 + row + w}, 6.0});
    for (auto* f : {&released, &kept}) f->expose(doses, 0.1 * k, 0.1 * (k + 1));
    released.release_faded(0.1 * (k + 1));
    peak_cells = std::max(peak_cells, released.touched_cells());
    peak_bytes = std::max(peak_bytes, released.storage_bytes());
    if (bytes_at_window == 0 && 0.1 * (k + 1) >= window) bytes_at_window = released.storage_bytes();
  }
  // Each step lights one new column of 6 cells (the spot moves 1.67 columns): the field keeps
  // at most those of the last `window` seconds.
  const std::size_t bound = static_cast<std::size_t>(std::ceil(window / 0.1)) * 6 + 6;
  EXPECT_LE(peak_cells, bound);
  EXPECT_GT(peak_cells, bound / 2);  // the bound is not loose: the window's trail is kept
  EXPECT_GT(kept.touched_cells(), 5 * peak_cells);
  // Memory: no more than at the first release plus the hash's and block list's slack.
  EXPECT_LE(peak_bytes, 2 * bytes_at_window);
  EXPECT_GT(kept.storage_bytes(), 5 * peak_bytes);
  // What is kept reads as the unreleased field does (bit for bit: same states).
  released.for_each_touched([&](CellIndex c) {
    ASSERT_EQ(released.coloured_fraction(c, 3600.0), kept.coloured_fraction(c, 3600.0));
  });
}

TEST(PhotochromicField, ForEachTouchedVisitsExactlyTheExposedCells) {
  auto field = small_field(test_material());
  const std::set<std::pair<int, int>> exposed = {{0, 0}, {7, 7}, {8, 7}, {499, 499}, {123, 45}};
  for (const auto& [ix, iy] : exposed) field.expose({ix, iy}, 1.0, 0.0, 1.0);
  field.expose({3, 3}, 0.0, 0.0, 1.0);  // no UV: not touched
  std::set<std::pair<int, int>> visited;
  int calls = 0;
  field.for_each_touched([&](CellIndex c) {
    visited.emplace(c.ix, c.iy);
    ++calls;
  });
  EXPECT_EQ(visited, exposed);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(field.touched_cells(), 5u);
}

TEST(PhotochromicField, LargeBatchesInAnyOrderEqualTheCellBySumsInAscendingDoseOrder) {
  // Batches like a swarm's (several raster-ordered runs, cells shared between runs) and in
  // random order, with repeated cells whose doses come unsorted: every cell ends exactly as if
  // exposed alone to the sum of its doses taken in ascending order.
  const auto m = test_material();
  core::RandomStream random(5, "test/photochromic/batches");
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<CellDose> doses;
    const int runs = 1 + static_cast<int>(random.below(9));
    for (int r = 0; r < runs; ++r) {
      const int x0 = static_cast<int>(random.below(60)), y0 = static_cast<int>(random.below(60));
      const int w = 1 + static_cast<int>(random.below(20)),
                h = 1 + static_cast<int>(random.below(20));
      for (int iy = y0; iy < y0 + h; ++iy) {
        for (int ix = x0; ix < x0 + w; ++ix) doses.push_back({{ix, iy}, random.uniform(0.0, 0.5)});
      }
    }
    if (trial % 2 == 1) {  // any order at all
      for (std::size_t k = doses.size(); k > 1; --k)
        std::swap(doses[k - 1], doses[random.below(k)]);
    }
    auto batch = small_field(m);
    batch.expose(doses, 1.0, 1.1);
    std::map<std::pair<int, int>, std::vector<double>> per_cell;
    for (const auto& d : doses) per_cell[{d.cell.ix, d.cell.iy}].push_back(d.dose);
    auto single = small_field(m);
    for (auto& [cell, list] : per_cell) {
      std::sort(list.begin(), list.end());
      double sum = 0.0;
      for (double d : list) sum += d;
      single.expose({cell.first, cell.second}, sum / (1.1 - 1.0), 1.0, 1.1);
    }
    ASSERT_EQ(batch.touched_cells(), per_cell.size());
    for (const auto& [cell, list] : per_cell) {
      const CellIndex c{cell.first, cell.second};
      ASSERT_EQ(batch.coloured_fraction(c, 3.0), single.coloured_fraction(c, 3.0))
          << "trial " << trial << ", cell (" << c.ix << ", " << c.iy << ")";
    }
    // The batch's cells, each once: in raster order when some cell came twice (sorted), else
    // in the batch's own order.
    std::vector<std::pair<int, int>> seen;
    batch.for_each_last_exposed([&](CellIndex c, const CellState& state) {
      EXPECT_EQ(state.time, 1.1);
      seen.push_back({c.iy, c.ix});
    });
    std::vector<std::pair<int, int>> expected;
    if (per_cell.size() < doses.size()) {
      for (const auto& [cell, list] : per_cell) expected.push_back({cell.second, cell.first});
      std::sort(expected.begin(), expected.end());
    } else {
      for (const auto& d : doses) expected.push_back({d.cell.iy, d.cell.ix});
    }
    EXPECT_EQ(seen, expected);
    EXPECT_TRUE(batch.last_batch_applied());
    batch.settle(4.0);
    EXPECT_FALSE(batch.last_batch_applied());
  }
}

namespace {
// Distance between two doubles in units in the last place of the reference.
double ulps(double value, double reference) {
  if (value == reference) return 0.0;
  const double ulp = std::nextafter(std::abs(reference), INFINITY) - std::abs(reference);
  return std::abs(value - reference) / ulp;
}
}  // namespace

TEST(Rise, IsMinusExpm1OfMinusZWithinOneUlp) {
  // 1 − e^{−z} over its whole range: tiny doses (relative precision kept), the reduction's
  // steps (z near multiples of ln 2 / 2, where n changes), random z up to saturation, and
  // saturation itself.
  std::vector<double> zs = {0.0, 5e-324, 1e-310, 1e-300, 1e-100, 1e-30,  1e-17, 1e-9, 1e-3,  0.25,
                            0.5, 1.0,    2.0,    10.0,   37.0,   39.999, 40.0,  41.0, 700.0, 1e300};
  for (int k = 1; k < 120; ++k) {
    const double edge = 0.5 * k * std::log(2.0);
    for (double z : {std::nextafter(edge, 0.0), edge, std::nextafter(edge, 100.0)}) zs.push_back(z);
  }
  core::RandomStream random(3, "test/photochromic/rise");
  for (int k = 0; k < 200000; ++k) {
    zs.push_back(random.uniform(0.0, 45.0));
    zs.push_back(std::pow(10.0, random.uniform(-300.0, 1.0)));
  }
  double worst = 0.0;
  for (double z : zs) {
    const double value = photochromic::rise(z);
    const double reference = -std::expm1(-z);
    ASSERT_GE(value, 0.0) << "z = " << z;
    ASSERT_LE(value, 1.0) << "z = " << z;
    worst = std::max(worst, ulps(value, reference));
    ASSERT_LE(ulps(value, reference), 1.0)
        << "z = " << z << ": " << value << " against " << reference;
  }
  RecordProperty("worst_ulps", std::to_string(worst));
  EXPECT_EQ(photochromic::rise(INFINITY), 1.0);
  EXPECT_EQ(photochromic::rise(NAN), 1.0);
}

TEST(Rise, BatchEqualsTheScalarRiseBitForBitOnBothPaths) {
  core::RandomStream random(4, "test/photochromic/rise-batch");
  std::vector<double> z(1003);  // not a multiple of 4
  for (std::size_t k = 0; k < z.size(); ++k) {
    z[k] = k % 3 == 0 ? random.uniform(0.0, 45.0) : std::pow(10.0, random.uniform(-30.0, 1.7));
  }
  z[7] = 40.0;
  z[8] = 0.0;
  z[9] = INFINITY;
  z[10] = NAN;
  struct Restore {
    ~Restore() { core::simd::allow_avx2(true); }
  } restore;
  for (bool wide : {true, false}) {
    core::simd::allow_avx2(wide);
    std::vector<double> out(z.size(), -1.0);
    photochromic::rise_batch(z.data(), out.data(), z.size());
    for (std::size_t k = 0; k < z.size(); ++k) {
      const double scalar = photochromic::rise(z[k]);
      ASSERT_EQ(std::memcmp(&out[k], &scalar, sizeof(double)), 0)
          << (wide ? "AVX2" : "portable") << " path, z = " << z[k];
    }
  }
}

TEST(PhotochromicField, BatchKineticsAreBitIdenticalOnBothPaths) {
  // The AVX2 lit piece (4 cells at a time) against the portable one: batches over cells lit
  // again after dark gaps of different lengths, fresh cells, and denormal doses (k_uv = 0 in a
  // group of 4), compared bit for bit cell by cell.
  const auto m = test_material();
  struct Restore {
    ~Restore() { core::simd::allow_avx2(true); }
  } restore;
  std::vector<PhotochromicField> fields;
  for (bool wide : {true, false}) {
    core::simd::allow_avx2(wide);
    core::RandomStream random(21, "test/photochromic/batch-paths");
    auto field = small_field(m);
    for (int step = 0; step < 40; ++step) {
      std::vector<CellDose> doses;
      for (int iy = 10; iy < 22; ++iy) {
        for (int ix = 30; ix < 43; ++ix) {
          if (random.uniform() < 0.6) {
            const double dose = random.uniform() < 0.05 ? 4e-320 : random.uniform(0.0, 0.4);
            doses.push_back({{ix + step % 5, iy}, dose});
          }
        }
      }
      field.expose(doses, 0.1 * step, 0.1 * (step + 1));
    }
    fields.push_back(std::move(field));
  }
  ASSERT_EQ(fields[0].touched_cells(), fields[1].touched_cells());
  std::size_t compared = 0;
  fields[0].for_each_touched([&](CellIndex c) {
    const auto a = fields[0].population_fractions(c, 4.0);
    const auto b = fields[1].population_fractions(c, 4.0);
    ASSERT_EQ(std::memcmp(a.data(), b.data(), sizeof(a)), 0)
        << "cell (" << c.ix << ", " << c.iy << ")";
    ++compared;
  });
  EXPECT_GT(compared, 100u);
}

TEST(PhotochromicField, BatchesOfDistinctCellsInAnyOrderEqualTheCellByCellExposures) {
  // Batches naming each cell once are applied in their own order (no sort): the same cells,
  // bit for bit, as one exposure per cell, also when the next batch names the same cells again
  // (a cell of the previous batch is not a repeat of this one).
  const auto m = test_material();
  core::RandomStream random(11, "test/photochromic/distinct-batches");
  auto batch = small_field(m);
  auto single = small_field(m);
  for (int step = 0; step < 30; ++step) {
    std::vector<CellDose> doses;
    for (int iy = 20; iy < 32; ++iy) {
      for (int ix = 40; ix < 52; ++ix) doses.push_back({{ix, iy}, random.uniform(0.0, 0.5)});
    }
    for (std::size_t k = doses.size(); k > 1; --k) std::swap(doses[k - 1], doses[random.below(k)]);
    doses.resize(doses.size() / 2 + random.below(doses.size() / 2));
    const double t0 = 0.1 * step, t1 = 0.1 * (step + 1);
    batch.expose(doses, t0, t1);
    for (const auto& d : doses) single.expose(d.cell, d.dose / (t1 - t0), t0, t1);
    std::size_t visited = 0;
    batch.for_each_last_exposed([&](CellIndex c, const CellState&) {
      ASSERT_LT(visited, doses.size());
      EXPECT_EQ(c, doses[visited].cell);  // the batch's own order
      ++visited;
    });
    EXPECT_EQ(visited, doses.size());
  }
  ASSERT_EQ(batch.touched_cells(), single.touched_cells());
  for (int iy = 20; iy < 32; ++iy) {
    for (int ix = 40; ix < 52; ++ix) {
      ASSERT_EQ(batch.coloured_fraction({ix, iy}, 5.0), single.coloured_fraction({ix, iy}, 5.0))
          << "cell (" << ix << ", " << iy << ")";
    }
  }
}

TEST(PhotochromicField, BatchSumsRepeatedCellsAndIgnoresOrder) {
  const auto m = test_material();
  auto single = small_field(m);
  auto batch = small_field(m);
  auto shuffled = small_field(m);
  const double t0 = 2.0, t1 = 2.02;
  std::vector<CellDose> doses = {{{10, 10}, 0.1}, {{11, 10}, 0.25},   {{10, 10}, 0.3},
                                 {{90, 3}, 0.05}, {{10, 10}, 0.0125}, {{11, 10}, 0.0}};
  batch.expose(doses, t0, t1);
  std::vector<CellDose> reversed(doses.rbegin(), doses.rend());
  std::rotate(reversed.begin(), reversed.begin() + 2, reversed.end());
  shuffled.expose(reversed, t0, t1);
  single.expose({10, 10}, (0.0125 + 0.1 + 0.3) / (t1 - t0), t0, t1);
  single.expose({11, 10}, 0.25 / (t1 - t0), t0, t1);
  single.expose({90, 3}, 0.05 / (t1 - t0), t0, t1);
  for (CellIndex c : {CellIndex{10, 10}, CellIndex{11, 10}, CellIndex{90, 3}}) {
    EXPECT_EQ(batch.coloured_fraction(c, 5.0), shuffled.coloured_fraction(c, 5.0));
    EXPECT_LT(relative_error(batch.coloured_fraction(c, 5.0), single.coloured_fraction(c, 5.0)),
              1e-14);
  }
  EXPECT_EQ(batch.touched_cells(), 3u);

  // A bad entry anywhere rejects the whole batch before anything is applied.
  const std::vector<CellDose> bad = {{{20, 20}, 0.1}, {{500, 0}, 0.1}};
  EXPECT_THROW(batch.expose(bad, 3.0, 3.02), std::out_of_range);
  const std::vector<CellDose> negative = {{{20, 20}, 0.1}, {{21, 20}, -0.1}};
  EXPECT_THROW(batch.expose(negative, 3.0, 3.02), std::invalid_argument);
  const std::vector<CellDose> early = {{{20, 20}, 0.1}, {{10, 10}, 0.1}};
  EXPECT_THROW(batch.expose(early, 1.0, 1.02), std::invalid_argument);  // before t1 = 2.02
  EXPECT_EQ(batch.touched_cells(), 3u);
  EXPECT_THROW(batch.expose(doses, 3.0, 3.0), std::invalid_argument);
}

TEST(PhotochromicField, TimeMustNotRunBackwards) {
  auto field = small_field(test_material());
  const CellIndex cell{1, 2};
  EXPECT_EQ(field.coloured_fraction(cell, -5.0), 0.0);  // never lit: white at any time
  EXPECT_EQ(field.colourable_fraction(cell), 1.0);
  field.expose(cell, 10.0, 1.0, 2.0);
  EXPECT_THROW(field.expose(cell, 10.0, 1.5, 3.0), std::invalid_argument);
  EXPECT_THROW(field.coloured_fraction(cell, 1.5), std::invalid_argument);
  EXPECT_THROW(field.settle(1.9), std::invalid_argument);
  EXPECT_THROW(field.expose(cell, -1.0, 2.0, 3.0), std::invalid_argument);
  EXPECT_THROW(field.expose(cell, 1.0, 3.0, 2.5), std::invalid_argument);
  EXPECT_THROW(field.expose({-1, 0}, 1.0, 3.0, 4.0), std::out_of_range);
  EXPECT_THROW(field.coloured_fraction({0, 500}, 3.0), std::out_of_range);
  EXPECT_NO_THROW(field.expose(cell, 10.0, 2.0, 3.0));  // contiguous exposures are fine
  EXPECT_GT(field.coloured_fraction(cell, 3.0), 0.0);
}

TEST(PhotochromicField, GeometryMapsPointsToCells) {
  const auto m = test_material();
  PhotochromicField field(m, -1.0, 1.0, 0.0, 0.5, 0.3);  // 2 m / 0.3 m -> 7 columns
  EXPECT_EQ(field.columns(), 7);
  EXPECT_EQ(field.rows(), 2);
  EXPECT_EQ(field.cell_at({-1.0, 0.0}), (CellIndex{0, 0}));
  EXPECT_EQ(field.cell_at({1.0, 0.5}), (CellIndex{6, 1}));
  EXPECT_EQ(field.cell_at({-0.65, 0.31}), (CellIndex{1, 1}));
  EXPECT_FALSE(field.cell_at({1.0001, 0.2}).has_value());
  EXPECT_FALSE(field.cell_at({0.0, -1e-9}).has_value());
  EXPECT_FALSE(field.cell_at({std::nan(""), 0.2}).has_value());
  const Eigen::Vector2d centre = field.cell_centre({1, 1});
  EXPECT_DOUBLE_EQ(centre.x(), -0.55);
  EXPECT_DOUBLE_EQ(centre.y(), 0.45);
  EXPECT_EQ(field.cell_at(centre), (CellIndex{1, 1}));
  EXPECT_THROW(PhotochromicField(m, 0.0, 0.0, 0.0, 1.0, 0.01), std::invalid_argument);
  EXPECT_THROW(PhotochromicField(m, 0.0, 1.0, 0.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(PhotochromicField(m, 0.0, 1e6, 0.0, 1.0, 1e-6), std::invalid_argument);
}

TEST(PhotochromicField, RejectsAnInvalidMaterialNamingTheField) {
  auto m = test_material();
  m.slow_fading_rate = -0.1;
  m.fatigue_per_conversion = 2.0;
  try {
    small_field(m);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("slow_fading_rate = -0.1: must be > 0"));
    EXPECT_THAT(e.what(), HasSubstr("fatigue_per_conversion = 2: must be in [0, 1]"));
  }
  EXPECT_TRUE(test_material().validate().empty());
}

// ------------------------------------------------------------------------------------------
// Appearance

TEST(PhotochromicAppearance, BeerLambertDoublePass) {
  const auto m = test_material();
  EXPECT_EQ(reflectance(m, 0.0), m.white_reflectance);
  const Eigen::Vector3d full = reflectance(m, 1.0);
  EXPECT_DOUBLE_EQ(full[0], 0.85 * std::pow(10.0, -0.16));
  EXPECT_DOUBLE_EQ(full[1], 0.85 * 0.1);
  EXPECT_DOUBLE_EQ(full[2], 0.85 * std::pow(10.0, -0.24));
  // Magenta: green darkens most.
  EXPECT_LT(full[1], full[0]);
  EXPECT_LT(full[1], full[2]);
  const double x_det = detection_fraction(m);
  EXPECT_NEAR(x_det, -std::log10(0.9) / 1.0, 1e-15);
  EXPECT_NEAR(green_drop(m, x_det), 0.10, 1e-15);
  EXPECT_NEAR(1.0 - reflectance(m, x_det)[1] / m.white_reflectance[1], 0.10, 1e-15);
  EXPECT_TRUE(detectable(m, x_det * 1.001));
  EXPECT_FALSE(detectable(m, x_det * 0.999));
  EXPECT_FALSE(detectable(m, 0.0));
}

// ------------------------------------------------------------------------------------------
// The shipped material

core::ModelDocument shipped_document() {
  return core::ModelDocument::load_file(std::filesystem::path(HABANERO_MODELS_DIR) / "floor" /
                                        "phormica.xml");
}

TEST(PhormicaMaterial, LoadsTheShippedFile) {
  const auto m = load_photochromic_material(shipped_document());
  EXPECT_EQ(m.name, "phormica");
  EXPECT_TRUE(m.validate().empty());
  EXPECT_GT(m.colouring_per_irradiance, 0.0);
  EXPECT_GE(m.fast_fading_rate, m.slow_fading_rate);
  EXPECT_FALSE(m.arrhenius);
  EXPECT_EQ(m.fast_activation_energy, 80000.0);
  EXPECT_EQ(m.fatigue_per_conversion, 0.0);
  EXPECT_GT(m.coloured_density[1], m.coloured_density[0]);  // magenta absorbs green most
  EXPECT_GT(m.coloured_density[1], m.coloured_density[2]);
}

// Seconds from the end of the UV until the cell stops being detectable, found at 10 ms steps.
double time_to_vanish(const PhotochromicField& field, CellIndex cell, double t_off) {
  for (double s = 0.0; s < 300.0; s += 0.01) {
    if (!detectable(field.material(), field.coloured_fraction(cell, t_off + s))) return s;
  }
  return 300.0;
}

TEST(PhormicaMaterial, SaturatedTrailBecomesUndetectableAfterAboutFiftySeconds) {
  const auto m = load_photochromic_material(shipped_document());
  PhotochromicField field(m, 0.0, 1.0, 0.0, 1.0, 0.002);
  // The assumption of models/floor/phormica.xml: a thick trail laid at 0.1 m/s, 0.3 s under
  // 20 W/m^2; and a cell held under the UV until photostationary.
  const CellIndex trail{100, 100}, saturated{200, 100};
  field.expose(trail, 20.0, 0.0, 0.3);
  field.expose(saturated, 20.0, 0.0, 60.0);
  EXPECT_GT(field.coloured_fraction(trail, 0.3), 0.9);
  EXPECT_TRUE(detectable(m, field.coloured_fraction(trail, 0.3)));
  const double trail_life = time_to_vanish(field, trail, 0.3);
  const double saturated_life = time_to_vanish(field, saturated, 60.0);
  EXPECT_NEAR(trail_life, 50.0, 5.0);
  EXPECT_NEAR(saturated_life, 50.0, 5.0);
  // And it is visibly fading well before: paler after 10 s.
  EXPECT_LT(field.coloured_fraction(trail, 10.3), 0.5 * field.coloured_fraction(trail, 0.3));
}

// ------------------------------------------------------------------------------------------
// Loader errors: "file:line: ..." as ModelReader formats them.

// A valid file, line by line, so each test can break one line and know its number.
std::vector<std::string> valid_lines() {
  return {
      R"(<?xml version="1.0"?>)",                                                     // 1
      R"(<material name="x">)",                                                       // 2
      R"(  <colouring per_irradiance="0.5"/>)",                                       // 3
      R"(  <fading fast_share="0.6" fast_rate="0.2" slow_rate="0.042"/>)",            // 4
      R"(  <arrhenius enabled="false" fast_activation_energy="8e4")",                 // 5
      R"(             slow_activation_energy="8e4" reference_temperature="298.15")",  // 6
      R"(             temperature="298.15"/>)",                                       // 7
      R"(  <fatigue per_conversion="0"/>)",                                           // 8
      R"(  <appearance>)",                                                            // 9
      R"(    <white r="0.85" g="0.85" b="0.85"/>)",                                   // 10
      R"(    <density r="0.08" g="0.5" b="0.12"/>)",                                  // 11
      R"(  </appearance>)",                                                           // 12
      R"(  <detection green_drop="0.1"/>)",                                           // 13
      R"(</material>)",                                                               // 14
  };
}

std::string join(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

// The ModelError message of loading `text` as "bad.xml", or "" if it loads.
std::string load_error(const std::string& text) {
  try {
    load_photochromic_material(core::ModelDocument::parse(text, "bad.xml"));
  } catch (const core::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(PhotochromicMaterialFile, ValidTextLoads) {
  EXPECT_EQ(load_error(join(valid_lines())), "");
  const auto m = load_photochromic_material(core::ModelDocument::parse(join(valid_lines()), "ok"));
  EXPECT_EQ(m.slow_fading_rate, 0.042);
  EXPECT_EQ(m.coloured_density, Eigen::Vector3d(0.08, 0.5, 0.12));
}

TEST(PhotochromicMaterialFile, OptionalElementsMayBeOmitted) {
  auto lines = valid_lines();
  lines.erase(lines.begin() + 4, lines.begin() + 8);  // <arrhenius> and <fatigue>
  const auto m = load_photochromic_material(core::ModelDocument::parse(join(lines), "min.xml"));
  EXPECT_FALSE(m.arrhenius);
  EXPECT_EQ(m.fatigue_per_conversion, 0.0);
}

TEST(PhotochromicMaterialFile, MissingAttributeNamesFileAndLine) {
  auto lines = valid_lines();
  lines[3] = R"(  <fading fast_share="0.6" fast_rate="0.2"/>)";
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error, HasSubstr("bad.xml:4: <fading> is missing required attribute 'slow_rate'"));
}

TEST(PhotochromicMaterialFile, NegativeRateNamesFileAndLine) {
  auto lines = valid_lines();
  lines[3] = R"(  <fading fast_share="0.6" fast_rate="0.2" slow_rate="-0.042"/>)";
  const std::string error = load_error(join(lines));
  EXPECT_THAT(
      error,
      HasSubstr("bad.xml:4: <fading> attribute 'slow_rate' = '-0.042': must be in (0, 1000]"));
}

TEST(PhotochromicMaterialFile, OutOfRangeValuesAreAllReported) {
  auto lines = valid_lines();
  lines[3] = R"(  <fading fast_share="1.5" fast_rate="0.01" slow_rate="0.042"/>)";
  lines[10] = R"(    <density r="0.08" g="0" b="0.12"/>)";
  lines[12] = R"(  <detection green_drop="1"/>)";
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error,
              HasSubstr("bad.xml:4: <fading> attribute 'fast_share' = '1.5': must be in [0, 1]"));
  EXPECT_THAT(
      error, HasSubstr("bad.xml:4: <fading> attribute 'fast_rate' = '0.01': must be >= slow_rate"));
  EXPECT_THAT(error, HasSubstr("bad.xml:11: <density> attribute 'g' = '0': must be in (0, 20]"));
  EXPECT_THAT(error,
              HasSubstr("bad.xml:13: <detection> attribute 'green_drop' = '1': must be in (0, 1)"));
}

TEST(PhotochromicMaterialFile, UnknownElementAndAttributeNameFileAndLine) {
  auto lines = valid_lines();
  lines.insert(lines.begin() + 8, R"(  <glitter amount="1"/>)");    // becomes line 9
  lines[11] = R"(    <density r="0.08" g="0.5" b="0.12" a="1"/>)";  // line 12
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error, HasSubstr("bad.xml:9: unknown element <glitter> inside <material>"));
  EXPECT_THAT(error, HasSubstr("bad.xml:12: <density> has unknown attribute 'a'"));
}

TEST(PhotochromicMaterialFile, MissingElementAndWrongRoot) {
  auto lines = valid_lines();
  lines.erase(lines.begin() + 12);  // <detection>
  EXPECT_THAT(load_error(join(lines)),
              HasSubstr("bad.xml:2: <material> is missing required element <detection>"));
  lines = valid_lines();
  lines[1] = R"(<floor name="x">)";
  lines[13] = R"(</floor>)";
  EXPECT_THAT(load_error(join(lines)),
              HasSubstr("bad.xml:2: root element is <floor>, expected <material>"));
}

TEST(PhotochromicMaterialFile, BrokenXmlNamesFileAndLine) {
  auto lines = valid_lines();
  lines[2] = R"(  <colouring per_irradiance="0.5">)";  // never closed
  // tinyxml2 blames the element left open.
  EXPECT_THAT(load_error(join(lines)), HasSubstr("bad.xml:3: broken XML"));
  lines = valid_lines();
  lines[5] = R"(             slow_activation_energy="8e4 reference_temperature="298.15")";
  const std::string error = load_error(join(lines));
  EXPECT_THAT(error, HasSubstr("bad.xml:5: broken XML"));
}

TEST(PhotochromicMaterialFile, LoadFileReportsItsPath) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "phormica_negative_rate.xml";
  auto lines = valid_lines();
  lines[2] = R"(  <colouring per_irradiance="-3"/>)";
  {
    std::ofstream out(path);
    out << join(lines);
  }
  try {
    load_photochromic_material(core::ModelDocument::load_file(path));
    FAIL() << "expected core::ModelError";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ":3: <colouring> attribute 'per_irradiance'"));
    EXPECT_THAT(e.what(), HasSubstr("must be in [0, 10000]"));
  }
  std::filesystem::remove(path);
}

TEST(PhotochromicMaterialFile, OverrideErrorsSayTheyCameFromTheCommandLine) {
  auto document = shipped_document();
  ASSERT_TRUE(document.apply_override("material.fading.slow_rate", "-1"));
  try {
    load_photochromic_material(document);
    FAIL() << "expected core::ModelError";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("phormica.xml:"));
    EXPECT_THAT(e.what(),
                HasSubstr("(from --set material.fading.slow_rate): must be in (0, 1000]"));
  }
  auto warm = shipped_document();
  ASSERT_TRUE(warm.apply_override("material.arrhenius.enabled", "true"));
  ASSERT_TRUE(warm.apply_override("material.arrhenius.temperature", "308.15"));
  const auto m = load_photochromic_material(warm);
  EXPECT_TRUE(m.arrhenius);
  EXPECT_NEAR(m.fading_rate(Population::kSlow) / m.slow_fading_rate, 2.85, 0.01);
}

}  // namespace
}  // namespace habanero::photochromic
