// Box statistics and Friedman rank summaries against R 4.2.2 (the tests do not call R). Each
// test quotes the R command and its output, printed with options(digits = 17) / format(x,
// digits = 17). Tolerances are 1e-9 relative (values near 0 get the same bound in absolute).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "study/statistics.h"

namespace habanero::study {
namespace {

void expect_near_rel(double actual, double expected) {
  EXPECT_NEAR(actual, expected, 1e-9 * std::max(1.0, std::abs(expected)))
      << "expected " << expected;
}

void expect_box(const BoxStats& s, int n, std::vector<double> five, double notch_low,
                double notch_high) {
  EXPECT_EQ(s.n, n);
  expect_near_rel(s.min, five[0]);
  expect_near_rel(s.lower_hinge, five[1]);
  expect_near_rel(s.median, five[2]);
  expect_near_rel(s.upper_hinge, five[3]);
  expect_near_rel(s.max, five[4]);
  expect_near_rel(s.notch_low, notch_low);
  expect_near_rel(s.notch_high, notch_high);
}

// For every sample below, R gives the same five numbers for fivenum(x) and
// boxplot.stats(x, coef = 0)$stats, and $n is length(x).

TEST(BoxStats, OddSampleWithTies) {
  // x <- c(3, 1, 4, 1, 5, 9, 2, 6, 5)
  // fivenum(x)                -> 1 2 4 5 9
  // boxplot.stats(x)$conf     -> 2.4199999999999999 5.5800000000000001
  expect_box(box_stats({3, 1, 4, 1, 5, 9, 2, 6, 5}), 9, {1, 2, 4, 5, 9}, 2.4199999999999999,
             5.5800000000000001);
}

TEST(BoxStats, EvenSampleHingesFallBetweenValues) {
  // x <- c(2.5, 3.1, 0.7, 4.8, 3.1, 9.6, 1.2, 5.5)
  // fivenum(x)            -> 0.69999999999999996 1.85000000000000009 3.10000000000000009
  //                          5.15000000000000036 9.59999999999999964
  // boxplot.stats(x)$conf -> 1.2565726214466706 4.9434273785533298
  expect_box(box_stats({2.5, 3.1, 0.7, 4.8, 3.1, 9.6, 1.2, 5.5}), 8, {0.7, 1.85, 3.1, 5.15, 9.6},
             1.2565726214466706, 4.9434273785533298);
}

TEST(BoxStats, WhiskersReachAnOutlier) {
  // x <- c(10, 20, 20, 30, 40, 100)
  // fivenum(x)                       -> 10 20 25 40 100
  // boxplot.stats(x, coef = 0)$stats -> 10 20 25 40 100
  // boxplot.stats(x)$stats           -> 10 20 25 40 40, $out 100 (the default coef = 1.5,
  //                                     which the paper's figures do not use)
  // boxplot.stats(x)$conf            -> 12.099354021341927 37.900645978658076
  expect_box(box_stats({10, 20, 20, 30, 40, 100}), 6, {10, 20, 25, 40, 100}, 12.099354021341927,
             37.900645978658076);
}

TEST(BoxStats, EvenSampleOfTenWithTies) {
  // x <- c(0.12, 0.35, 0.35, 0.41, 0.58, 0.73, 0.73, 0.73, 0.95, 1.40)
  // fivenum(x)            -> 0.12 0.34999999999999998 0.65500000000000003 0.72999999999999998
  //                          1.39999999999999991
  // boxplot.stats(x)$conf -> 0.46513684928349053 0.84486315071650953
  // (given shuffled: the order of the input does not matter)
  expect_box(box_stats({0.73, 0.12, 1.40, 0.35, 0.73, 0.58, 0.95, 0.35, 0.41, 0.73}), 10,
             {0.12, 0.35, 0.655, 0.73, 1.40}, 0.46513684928349053, 0.84486315071650953);
}

TEST(BoxStats, TinySamples) {
  // fivenum(4.2) -> 4.2 4.2 4.2 4.2 4.2; boxplot.stats(4.2)$conf -> 4.2 4.2
  expect_box(box_stats({4.2}), 1, {4.2, 4.2, 4.2, 4.2, 4.2}, 4.2, 4.2);
  // fivenum(c(1, 3)) -> 1 1 2 3 3
  // boxplot.stats(c(1, 3))$conf -> -0.23445742854949003 4.23445742854949003
  expect_box(box_stats({1, 3}), 2, {1, 1, 2, 3, 3}, -0.23445742854949003, 4.23445742854949003);
  // x <- c(0.3, -1.2, 2.5); fivenum(x) -> -1.19999999999999996 -0.44999999999999996
  //                                       0.29999999999999999 1.39999999999999991 2.5
  // boxplot.stats(x)$conf -> -1.3875948368412763 1.9875948368412764
  expect_box(box_stats({0.3, -1.2, 2.5}), 3, {-1.2, -0.45, 0.3, 1.4, 2.5}, -1.3875948368412763,
             1.9875948368412764);
  // fivenum(c(2, 2, 2, 2)) -> 2 2 2 2 2; boxplot.stats(c(2, 2, 2, 2))$conf -> 2 2
  expect_box(box_stats({2, 2, 2, 2}), 4, {2, 2, 2, 2, 2}, 2, 2);
}

TEST(BoxStats, RejectsEmptyAndNonFiniteSamples) {
  EXPECT_THROW(box_stats({}), std::invalid_argument);
  EXPECT_THROW(box_stats({1.0, std::nan("")}), std::invalid_argument);
  EXPECT_THROW(box_stats({1.0, HUGE_VAL}), std::invalid_argument);
}

// Six blocks, three methods, with ties within blocks and one entirely tied block.
const std::vector<std::vector<double>>& TiedTable() {
  static const std::vector<std::vector<double>> table = {{2.1, 3.4, 3.4}, {1.0, 1.5, 2.0},
                                                         {5.0, 4.0, 6.0}, {2.2, 2.2, 2.2},
                                                         {0.5, 0.9, 0.7}, {3.0, 3.3, 3.1}};
  return table;
}

// Five blocks, four methods; one tie (block 5).
const std::vector<std::vector<double>>& FourMethods() {
  static const std::vector<std::vector<double>> table = {
      {10, 12, 15, 11}, {9, 14, 13, 10}, {11, 13, 16, 12}, {8, 12, 14, 9}, {10, 11, 17, 10}};
  return table;
}

// The R commands for the expected values below. T1 is TiedTable(), T2 FourMethods():
//   T1 <- rbind(c(2.1, 3.4, 3.4), c(1.0, 1.5, 2.0), c(5.0, 4.0, 6.0), c(2.2, 2.2, 2.2),
//               c(0.5, 0.9, 0.7), c(3.0, 3.3, 3.1))
//   T2 <- rbind(c(10, 12, 15, 11), c(9, 14, 13, 10), c(11, 13, 16, 12), c(8, 12, 14, 9),
//               c(10, 11, 17, 10))
//   f <- friedman.test(y)               # statistic, parameter (df), p.value
//   n <- nrow(y); k <- ncol(y); r <- t(apply(y, 1L, rank)); R <- colSums(r)
//   R / n                               # average ranks
//   # Conover's critical rank-sum difference, the expression of irace 3.5's aux2.friedman:
//   alpha <- 1 - conf.level; A <- sum(as.vector(r)^2)
//   cd <- qt(1 - alpha/2, df = (n - 1) * (k - 1)) *
//         (2 * (n * A - sum(R^2))/((n - 1) * (k - 1)))^(1/2)
//   cd / n                              # critical_difference
//   R / n - cd / (2 * n); R / n + cd / (2 * n)   # ci_low, ci_high

TEST(FriedmanRanks, TiedTableMatchesR) {
  // friedman.test(T1): Friedman chi-squared = 5.1579, df = 2, p-value = 0.07585
  //   statistic 5.1578947368421053, p.value 0.075853808127134562
  // R -> 8.0 13.5 14.5; R / n -> 1.3333333333333333 2.25 2.4166666666666665
  // conf.level = 0.95: A = 81.5, cd = 5.6806617426361177, cd / n = 0.94677695710601961
  //   ci low  0.85994485478032345 1.77661152144699019 1.94327818811365671
  //   ci high 1.8067218118863431  2.7233884785530096  2.8900551452196765
  const RankSummary s = friedman_ranks(TiedTable());
  EXPECT_EQ(s.blocks, 6);
  EXPECT_EQ(s.df, 2);
  expect_near_rel(s.statistic, 5.1578947368421053);
  expect_near_rel(s.p_value, 0.075853808127134562);
  ASSERT_EQ(s.average_ranks.size(), 3u);
  const std::vector<double> ranks = {1.3333333333333333, 2.25, 2.4166666666666665};
  const std::vector<double> low = {0.85994485478032345, 1.77661152144699019, 1.94327818811365671};
  const std::vector<double> high = {1.8067218118863431, 2.7233884785530096, 2.8900551452196765};
  for (std::size_t j = 0; j < 3; ++j) {
    expect_near_rel(s.average_ranks[j], ranks[j]);
    expect_near_rel(s.ci_low[j], low[j]);
    expect_near_rel(s.ci_high[j], high[j]);
  }
  expect_near_rel(s.critical_difference, 0.94677695710601961);
}

TEST(FriedmanRanks, FourMethodsMatchesRAtTwoConfidences) {
  // friedman.test(T2): Friedman chi-squared = 13.776, df = 3, p-value = 0.003227
  //   statistic 13.775510204081632, p.value 0.0032272069567491081
  // R -> 5.5 16.0 19.0 9.5; R / n -> 1.1 3.2 3.8 1.9; A = 149.5
  const std::vector<double> ranks = {1.1, 3.2, 3.8, 1.9};
  {
    // conf.level = 0.95: cd = 2.8128352679347444, cd / n = 0.56256705358694892
    //   ci low  0.81871647320652563 2.91871647320652583 3.51871647320652547 1.61871647320652556
    //   ci high 1.3812835267934744  3.4812835267934745  4.0812835267934746  2.1812835267934743
    const RankSummary s = friedman_ranks(FourMethods(), 0.95);
    EXPECT_EQ(s.blocks, 5);
    EXPECT_EQ(s.df, 3);
    expect_near_rel(s.statistic, 13.775510204081632);
    expect_near_rel(s.p_value, 0.0032272069567491081);
    expect_near_rel(s.critical_difference, 0.56256705358694892);
    const std::vector<double> low = {0.81871647320652563, 2.91871647320652583, 3.51871647320652547,
                                     1.61871647320652556};
    const std::vector<double> high = {1.3812835267934744, 3.4812835267934745, 4.0812835267934746,
                                      2.1812835267934743};
    for (std::size_t j = 0; j < 4; ++j) {
      expect_near_rel(s.average_ranks[j], ranks[j]);
      expect_near_rel(s.ci_low[j], low[j]);
      expect_near_rel(s.ci_high[j], high[j]);
    }
  }
  {
    // conf.level = 0.90: cd = 2.30092334039418, cd / n = 0.46018466807883601
    //   ci low  0.86990766596058211 2.96990766596058231 3.56990766596058196 1.66990766596058182
    //   ci high 1.3300923340394182  3.4300923340394180  4.0300923340394181  2.1300923340394178
    const RankSummary s = friedman_ranks(FourMethods(), 0.90);
    expect_near_rel(s.critical_difference, 0.46018466807883601);
    const std::vector<double> low = {0.86990766596058211, 2.96990766596058231, 3.56990766596058196,
                                     1.66990766596058182};
    const std::vector<double> high = {1.3300923340394182, 3.4300923340394180, 4.0300923340394181,
                                      2.1300923340394178};
    for (std::size_t j = 0; j < 4; ++j) {
      expect_near_rel(s.ci_low[j], low[j]);
      expect_near_rel(s.ci_high[j], high[j]);
    }
  }
}

// The documented property: two intervals are disjoint exactly when Conover's test, applied to
// the two rank sums, says the methods differ (|R_i - R_j| > rank-sum critical difference).
TEST(FriedmanRanks, IntervalsAreDisjointExactlyWhenConoverSeparates) {
  for (const auto* table : {&TiedTable(), &FourMethods()}) {
    for (double confidence : {0.8, 0.9, 0.95, 0.99}) {
      const RankSummary s = friedman_ranks(*table, confidence);
      const double n = s.blocks;
      const std::size_t k = s.average_ranks.size();
      for (std::size_t i = 0; i < k; ++i) {
        for (std::size_t j = i + 1; j < k; ++j) {
          const double rank_sum_gap = std::abs(s.average_ranks[i] - s.average_ranks[j]) * n;
          const bool differ = rank_sum_gap > s.critical_difference * n;
          const bool disjoint = s.ci_high[i] < s.ci_low[j] || s.ci_high[j] < s.ci_low[i];
          EXPECT_EQ(disjoint, differ) << "methods " << i << ", " << j << " at " << confidence;
        }
      }
    }
  }
  // T2 at 0.95: 1 vs 4 (gap 0.8) and 2 vs 3 (gap 0.6) both exceed cd / n = 0.5626, so they
  // are separated. At conf.level = 0.99, R gives cd = 3.943394, cd / n = 0.7886787: 1 vs 4 is
  // still separated, 2 vs 3 no longer.
  const RankSummary s95 = friedman_ranks(FourMethods(), 0.95);
  EXPECT_LT(s95.ci_high[0], s95.ci_low[3]);
  EXPECT_LT(s95.ci_high[1], s95.ci_low[2]);
  const RankSummary s99 = friedman_ranks(FourMethods(), 0.99);
  EXPECT_NEAR(s99.critical_difference, 0.7886787, 1e-7);  // R printed 7 digits
  EXPECT_LT(s99.ci_high[0], s99.ci_low[3]);
  EXPECT_GE(s99.ci_high[1], s99.ci_low[2]);
}

TEST(FriedmanRanks, UndefinedWhenEveryBlockIsTied) {
  // friedman.test(rbind(c(1, 1, 1), c(2, 2, 2))):
  //   Friedman chi-squared = NaN, df = 2, p-value = NA
  const RankSummary s = friedman_ranks({{1, 1, 1}, {2, 2, 2}});
  EXPECT_TRUE(std::isnan(s.statistic));
  EXPECT_TRUE(std::isnan(s.p_value));
  EXPECT_TRUE(std::isnan(s.critical_difference));
  EXPECT_THAT(s.average_ranks, ::testing::ElementsAre(2.0, 2.0, 2.0));
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_TRUE(std::isnan(s.ci_low[j]));
    EXPECT_TRUE(std::isnan(s.ci_high[j]));
  }
  // A single block: ranks, but no post-hoc difference (df = 0).
  const RankSummary one = friedman_ranks({{3.0, 1.0, 2.0}});
  EXPECT_THAT(one.average_ranks, ::testing::ElementsAre(3.0, 1.0, 2.0));
  EXPECT_TRUE(std::isnan(one.critical_difference));
}

TEST(FriedmanRanks, RejectsMalformedTablesAndConfidences) {
  EXPECT_THROW(friedman_ranks({}), std::invalid_argument);
  EXPECT_THROW(friedman_ranks({{1.0}, {2.0}}), std::invalid_argument);
  EXPECT_THROW(friedman_ranks({{1.0, 2.0}, {1.0}}), std::invalid_argument);
  EXPECT_THROW(friedman_ranks({{1.0, std::nan("")}, {1.0, 2.0}}), std::invalid_argument);
  EXPECT_THROW(friedman_ranks(FourMethods(), 0.0), std::invalid_argument);
  EXPECT_THROW(friedman_ranks(FourMethods(), 1.0), std::invalid_argument);
  EXPECT_THROW(friedman_ranks(FourMethods(), std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace habanero::study
