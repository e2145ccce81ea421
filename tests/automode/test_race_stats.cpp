// Expected numbers come from R (not installed here): each test names the R command that
// produces them. Where R's documentation publishes the output, that output is quoted; the other
// values were computed independently (ranks by hand, χ² tails of even degrees of freedom in
// closed form, exact signed-rank tails by enumerating the 2^n sign patterns) and agree with R.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "design/race_stats.h"

namespace habanero::automode {
namespace {

using ::testing::ElementsAre;

// R documentation of friedman.test (Hollander & Wolfe 1973, p. 140): times of 22 baseball
// players rounding first base by three methods.
const CostTable& RoundingTimes() {
  static const CostTable table = {
      {5.40, 5.50, 5.55}, {5.85, 5.70, 5.75}, {5.20, 5.60, 5.50}, {5.55, 5.50, 5.40},
      {5.90, 5.85, 5.70}, {5.45, 5.55, 5.60}, {5.40, 5.40, 5.35}, {5.45, 5.50, 5.35},
      {5.25, 5.15, 5.00}, {5.85, 5.80, 5.70}, {5.25, 5.20, 5.10}, {5.65, 5.55, 5.45},
      {5.60, 5.35, 5.45}, {5.05, 5.00, 4.95}, {5.50, 5.50, 5.40}, {5.45, 5.55, 5.50},
      {5.55, 5.55, 5.35}, {5.45, 5.50, 5.55}, {5.50, 5.45, 5.25}, {5.65, 5.60, 5.40},
      {5.70, 5.65, 5.55}, {6.30, 6.30, 6.25}};
  return table;
}

TEST(AverageRanks, TiesShareTheMeanOfTheirRanks) {
  // R: rank(c(3, 1, 4, 1, 5)) -> 3.0 1.5 4.0 1.5 5.0
  EXPECT_THAT(average_ranks({3, 1, 4, 1, 5}), ElementsAre(3.0, 1.5, 4.0, 1.5, 5.0));
  EXPECT_THAT(average_ranks({2, 2, 2}), ElementsAre(2.0, 2.0, 2.0));
}

TEST(Friedman, RoundingTimesMatchesTheRDocumentation) {
  // R: friedman.test(RoundingTimes)
  //   Friedman chi-squared = 11.143, df = 2, p-value = 0.003805
  const FriedmanResult f = friedman_test(RoundingTimes());
  EXPECT_NEAR(f.statistic, 11.142857142857142, 1e-12);  // 78/7
  EXPECT_EQ(f.df, 2);
  EXPECT_NEAR(f.p_value, 0.003805040775511363, 1e-12);  // exp(-78/14)
  EXPECT_THAT(f.rank_sums, ElementsAre(53.0, 47.0, 32.0));
  EXPECT_DOUBLE_EQ(f.sum_squared_ranks, 306.0);
  EXPECT_EQ(f.blocks, 22);
}

TEST(Friedman, FiveCandidatesWithoutTies) {
  // R: friedman.test(matrix(c(1,2,3,4,5, 2,1,3,5,4, 1,3,2,4,5, 1,2,4,3,5, 2,1,3,4,5,
  //                           1,2,3,5,4), nrow = 6, byrow = TRUE))
  //   Friedman chi-squared = 19.867, df = 4, p-value = 0.0005306
  const CostTable table = {{1, 2, 3, 4, 5}, {2, 1, 3, 5, 4}, {1, 3, 2, 4, 5},
                           {1, 2, 4, 3, 5}, {2, 1, 3, 4, 5}, {1, 2, 3, 5, 4}};
  const FriedmanResult f = friedman_test(table);
  EXPECT_NEAR(f.statistic, 19.866666666666667, 1e-12);
  EXPECT_EQ(f.df, 4);
  EXPECT_NEAR(f.p_value, 0.0005305920461795285, 1e-12);
  EXPECT_THAT(f.rank_sums, ElementsAre(8.0, 11.0, 18.0, 25.0, 28.0));
  EXPECT_DOUBLE_EQ(f.sum_squared_ranks, 330.0);
}

TEST(Friedman, TiesWithinBlocksCorrectTheStatistic) {
  // R: friedman.test(matrix(c(1,1,2, 3,2,2, 1,2,3, .5,.5,.5, 2,3,1, 1,2,2, 4,5,6),
  //                         nrow = 7, byrow = TRUE))
  //   Friedman chi-squared = 2, df = 2, p-value = 0.3679
  // Without the tie correction the statistic would be 12·4.5/84 = 0.643.
  const CostTable table = {{1, 1, 2}, {3, 2, 2}, {1, 2, 3}, {.5, .5, .5},
                           {2, 3, 1}, {1, 2, 2}, {4, 5, 6}};
  const FriedmanResult f = friedman_test(table);
  EXPECT_NEAR(f.statistic, 2.0, 1e-12);
  EXPECT_NEAR(f.p_value, std::exp(-1.0), 1e-12);
  EXPECT_THAT(f.rank_sums, ElementsAre(11.5, 14.5, 16.0));
  EXPECT_DOUBLE_EQ(f.sum_squared_ranks, 94.5);
}

TEST(Friedman, AllTiedTableIsNotANumber) {
  // R: friedman.test(matrix(1, nrow = 5, ncol = 3)) -> chi-squared = NaN, p-value = NA
  const FriedmanResult f = friedman_test(CostTable(5, std::vector<double>(3, 1.0)));
  EXPECT_TRUE(std::isnan(f.statistic));
  EXPECT_TRUE(std::isnan(f.p_value));
}

TEST(Friedman, RejectsMalformedTables) {
  EXPECT_THROW(friedman_test({}), std::invalid_argument);
  EXPECT_THROW(friedman_test({{1.0}, {2.0}}), std::invalid_argument);
  EXPECT_THROW(friedman_test({{1.0, 2.0}, {1.0}}), std::invalid_argument);
  EXPECT_THROW(friedman_test({{1.0, NAN}}), std::invalid_argument);
}

TEST(Conover, CriticalDifferenceAndSurvivors) {
  // irace 3.5 aux2.friedman on the five-candidate table above:
  //   t = qt(0.975, df = (6-1)*(5-1)) * sqrt(2 * (6*330 - sum(c(8,11,18,25,28)^2)) / 20)
  //     = 2.085963447 * sqrt(6.2) = 5.193980
  const CostTable table = {{1, 2, 3, 4, 5}, {2, 1, 3, 5, 4}, {1, 3, 2, 4, 5},
                           {1, 2, 4, 3, 5}, {2, 1, 3, 4, 5}, {1, 2, 3, 5, 4}};
  const ConoverResult c = conover_survivors(friedman_test(table), 0.05);
  EXPECT_NEAR(c.critical_difference, 2.085963447 * std::sqrt(6.2), 1e-8);
  EXPECT_EQ(c.best, 0);
  // 11 - 8 = 3 is within 5.19; 18 - 8 = 10 is not, and the walk stops there.
  EXPECT_THAT(c.survivors, ElementsAre(0, 1));
}

TEST(Conover, RoundingTimesKeepsOnlyTheWideAngle) {
  // t = qt(0.975, 42) * sqrt(2 * (22*306 - (53^2 + 47^2 + 32^2)) / 42)
  //   = 2.018081703 * sqrt(1380/42) = 11.56769
  const ConoverResult c = conover_survivors(friedman_test(RoundingTimes()), 0.05);
  EXPECT_NEAR(c.critical_difference, 2.018081703 * std::sqrt(1380.0 / 42.0), 1e-8);
  EXPECT_EQ(c.best, 2);
  EXPECT_THAT(c.survivors, ElementsAre(2));  // 47 - 32 = 15 > 11.57
}

TEST(Conover, EqualRankSumsKeepCandidateOrder) {
  // Candidates 1 and 2 tie for best; R's order() is stable, so 1 is the best.
  const CostTable table = {{3, 1, 2}, {3, 2, 1}, {3, 1, 2}, {3, 2, 1}};
  const ConoverResult c = conover_survivors(friedman_test(table), 0.05);
  EXPECT_EQ(c.best, 1);
  EXPECT_EQ(c.survivors.front(), 1);
}

TEST(Wilcoxon, ExactTestMatchesTheRDocumentation) {
  // R documentation of wilcox.test (Hollander & Wolfe 1973, p. 29): Hamilton depression scale
  // at the first (x) and second (y) visit of 9 patients.
  //   wilcox.test(x, y, paired = TRUE, alternative = "greater") -> V = 40, p-value = 0.01953
  //   wilcox.test(x, y, paired = TRUE, conf.int = TRUE)
  //     -> V = 40, p-value = 0.03906, (pseudo)median 0.46
  const std::vector<double> x = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  const WilcoxonResult w = wilcoxon_signed_rank(x, y);
  EXPECT_TRUE(w.exact);
  EXPECT_DOUBLE_EQ(w.statistic, 40.0);
  EXPECT_NEAR(w.p_value, 20.0 / 512.0, 1e-15);
  EXPECT_NEAR(w.pseudo_median, 0.46, 1e-12);
  EXPECT_EQ(w.nonzero, 9);
  // The same data the other way round: V = 45 - 40 = 5, same two-sided p-value.
  const WilcoxonResult swapped = wilcoxon_signed_rank(y, x);
  EXPECT_DOUBLE_EQ(swapped.statistic, 5.0);
  EXPECT_NEAR(swapped.p_value, 20.0 / 512.0, 1e-15);
  EXPECT_NEAR(swapped.pseudo_median, -0.46, 1e-12);
}

TEST(Wilcoxon, NormalApproximationWithContinuityCorrection) {
  // R: wilcox.test(x, y, paired = TRUE, exact = FALSE) -> V = 40, p-value = 0.04401
  //   z = (40 - 22.5 - 0.5) / sqrt(9*10*19/24)
  const std::vector<double> x = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  const WilcoxonResult w = wilcoxon_signed_rank(x, y, {.correct = true, .exact = 0});
  EXPECT_FALSE(w.exact);
  EXPECT_NEAR(w.p_value, 0.04401098401295146, 1e-12);
  // correct = FALSE: z = 17.5 / sqrt(71.25)
  const WilcoxonResult raw = wilcoxon_signed_rank(x, y, {.correct = false, .exact = 0});
  EXPECT_NEAR(raw.p_value, std::erfc(17.5 / std::sqrt(71.25) / std::sqrt(2.0)), 1e-12);
}

TEST(Wilcoxon, TiesAndZerosFallBackToTheCorrectedNormal) {
  // R: wilcox.test(c(3,5,2,7,4,6,5,8,1,9), c(1,5,3,4,2,6,2,5,2,4), paired = TRUE)
  //   V = 33, p-value = 0.04081 (warnings: cannot compute exact p-value with ties / zeroes)
  // Two zero differences are dropped (n = 8); |d| ranks have ties (Σ t³ - t = 36).
  const std::vector<double> x = {3, 5, 2, 7, 4, 6, 5, 8, 1, 9};
  const std::vector<double> y = {1, 5, 3, 4, 2, 6, 2, 5, 2, 4};
  const WilcoxonResult w = wilcoxon_signed_rank(x, y);
  EXPECT_FALSE(w.exact);
  EXPECT_EQ(w.nonzero, 8);
  EXPECT_DOUBLE_EQ(w.statistic, 33.0);
  EXPECT_NEAR(w.p_value, 0.04080536406696609, 1e-12);
  EXPECT_DOUBLE_EQ(w.pseudo_median, 2.25);
}

TEST(Wilcoxon, AllZeroDifferencesAreNotANumber) {
  const WilcoxonResult w = wilcoxon_signed_rank({1, 2, 3}, {1, 2, 3});
  EXPECT_EQ(w.nonzero, 0);
  EXPECT_TRUE(std::isnan(w.p_value));
  EXPECT_THROW(wilcoxon_signed_rank({1, 2}, {1}), std::invalid_argument);
}

TEST(RaceTest, TwoCandidatesOneNoWorseEverywhereDropsTheOtherWithoutATest) {
  // irace's aux_friedman: all(V1 <= V2) -> drop V2 with p = 0, even with ties.
  const RaceTestResult r = race_elimination_test({{1, 2}, {1, 1}, {0, 3}, {2, 2}, {1, 5}}, 0.95);
  EXPECT_TRUE(r.dropped_any);
  EXPECT_EQ(r.best, 0);
  EXPECT_THAT(r.survivors, ElementsAre(true, false));
  EXPECT_EQ(r.p_value, 0.0);
  const RaceTestResult s = race_elimination_test({{2, 1}, {3, 0}, {5, 5}, {4, 1}, {2, 1}}, 0.95);
  EXPECT_THAT(s.survivors, ElementsAre(false, true));
}

TEST(RaceTest, TwoCandidatesUseWilcoxon) {
  // The depression data as two candidates (cost = score): y is better, p = 0.039 < 0.05.
  CostTable table;
  const std::vector<double> x = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  for (std::size_t i = 0; i < x.size(); ++i) table.push_back({x[i], y[i]});
  const RaceTestResult r = race_elimination_test(table, 0.95);
  EXPECT_TRUE(r.dropped_any);
  EXPECT_EQ(r.best, 1);
  EXPECT_THAT(r.survivors, ElementsAre(false, true));
  EXPECT_NEAR(r.p_value, 20.0 / 512.0, 1e-15);
  // At 99% confidence the same difference is not significant: both stay.
  const RaceTestResult strict = race_elimination_test(table, 0.99);
  EXPECT_FALSE(strict.dropped_any);
  EXPECT_THAT(strict.survivors, ElementsAre(true, true));
}

TEST(RaceTest, FriedmanThenConover) {
  const CostTable table = {{1, 2, 3, 4, 5}, {2, 1, 3, 5, 4}, {1, 3, 2, 4, 5},
                           {1, 2, 4, 3, 5}, {2, 1, 3, 4, 5}, {1, 2, 3, 5, 4}};
  const RaceTestResult r = race_elimination_test(table, 0.95);
  EXPECT_TRUE(r.dropped_any);
  EXPECT_EQ(r.best, 0);
  EXPECT_THAT(r.survivors, ElementsAre(true, true, false, false, false));
  EXPECT_NEAR(r.p_value, 0.0005305920461795285, 1e-12);
}

TEST(RaceTest, NonSignificantFriedmanKeepsEveryone) {
  // p = 0.368 (see TiesWithinBlocksCorrectTheStatistic).
  const CostTable table = {{1, 1, 2}, {3, 2, 2}, {1, 2, 3}, {.5, .5, .5},
                           {2, 3, 1}, {1, 2, 2}, {4, 5, 6}};
  const RaceTestResult r = race_elimination_test(table, 0.95);
  EXPECT_FALSE(r.dropped_any);
  EXPECT_THAT(r.survivors, ElementsAre(true, true, true));
  // An all-tied table (p = NaN) keeps everyone too.
  const RaceTestResult tied = race_elimination_test(CostTable(6, {2.0, 2.0, 2.0}), 0.95);
  EXPECT_FALSE(tied.dropped_any);
  EXPECT_THAT(tied.survivors, ElementsAre(true, true, true));
  EXPECT_THROW(race_elimination_test(table, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace habanero::automode
