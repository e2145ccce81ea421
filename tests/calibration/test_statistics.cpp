// Statistical tests (label "slow"): over 50 random ground truths, how often do the fits' 95 %
// intervals contain the truth? Counted honestly per parameter; a well-calibrated interval
// covers 47.5 of 50 on average, and the binomial spread is about ±1.5.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "calibration/fit_motion.h"
#include "calibration/fit_photochromic.h"
#include "core/random.h"
#include "synthetic.h"
#include "test_support.h"

namespace habanero::calibration {
namespace {

using testing::truth_of;

constexpr int kTrials = 50;

struct Coverage {
  std::vector<std::string> names;
  std::map<std::string, int> covered;
  std::map<std::string, int> trials;
  int ill_conditioned = 0;

  void add(const FitSummary& s, const std::map<std::string, double>& truth) {
    ill_conditioned += s.ill_conditioned ? 1 : 0;
    for (const auto& p : s.parameters) {
      if (!p.fitted) continue;
      if (!trials.count(p.name)) names.push_back(p.name);
      ++trials[p.name];
      covered[p.name] += p.covers(truth.at(p.name)) ? 1 : 0;
    }
  }
  void print(const char* title) const {
    std::printf("%s: %d of %d fits ill-conditioned\n", title, ill_conditioned, kTrials);
    for (const auto& n : names) {
      std::printf("  %-28s covered %2d / %2d (%.0f %%)\n", n.c_str(), covered.at(n), trials.at(n),
                  100.0 * covered.at(n) / trials.at(n));
    }
  }
  void expect_at_least(int minimum) const {
    for (const auto& n : names) {
      EXPECT_EQ(trials.at(n), kTrials) << n;
      EXPECT_GE(covered.at(n), minimum) << n;
    }
  }
};

Coverage photochromic_coverage(double outlier_fraction, const char* stream) {
  Coverage coverage;
  const auto prior = testing::shipped_prior();
  for (int trial = 0; trial < kTrials; ++trial) {
    core::RandomStream rng(static_cast<std::uint64_t>(trial), stream);
    const auto truth = testing::random_material(rng);
    auto options = testing::default_floor_options();
    options.outlier_fraction = outlier_fraction;
    const auto data = testing::synthetic_floor(truth, options, rng);
    coverage.add(fit_photochromic(data, prior, PhotochromicFitOptions()).summary, truth_of(truth));
  }
  return coverage;
}

TEST(CalibrationStatistics, PhotochromicIntervalsCoverTheTruth) {
  const auto coverage = photochromic_coverage(0.0, "statistics/photochromic");
  coverage.print("photochromic, Gaussian noise");
  EXPECT_EQ(coverage.ill_conditioned, 0);
  coverage.expect_at_least(45);  // >= 90 % of the trials, per parameter
}

TEST(CalibrationStatistics, PhotochromicIntervalsCoverTheTruthWithOutliers) {
  const auto coverage = photochromic_coverage(0.05, "statistics/photochromic-outliers");
  coverage.print("photochromic, 5 % gross outliers");
  EXPECT_EQ(coverage.ill_conditioned, 0);
  coverage.expect_at_least(45);
}

TEST(CalibrationStatistics, MotionIntervalsCoverTheTruth) {
  Coverage coverage;
  for (int trial = 0; trial < kTrials; ++trial) {
    core::RandomStream rng(static_cast<std::uint64_t>(trial), "statistics/motion");
    const MotionParameters truth{rng.uniform(0.95, 1.05), rng.uniform(0.050, 0.058),
                                 rng.uniform(0.02, 0.12), rng.uniform(0.0, 0.05)};
    const auto data = testing::synthetic_tracking(truth, {}, rng);
    MotionFitOptions options;
    options.per_robot = false;  // the pooled intervals are under test
    const auto fit = fit_motion(data, 0.0205, 0.053, options);
    coverage.add(fit.summary, {{"motor.speed_factor", truth.speed_factor},
                               {"wheels.separation", truth.wheel_separation},
                               {"motor.time_constant", truth.motor_time_constant},
                               {"motor.lateral_slip", truth.lateral_slip}});
  }
  coverage.print("motion, tracker noise");
  EXPECT_EQ(coverage.ill_conditioned, 0);
  // The cluster jackknife covers about 93 % here (200-trial study, docs/calibration.md).
  coverage.expect_at_least(43);
}

}  // namespace
}  // namespace habanero::calibration
