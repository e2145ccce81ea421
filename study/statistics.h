#pragma once
// The statistics of a reality-gap study's figures: box plots' five numbers and notches as R's
// boxplot.stats() computes them, and the Friedman rank summary of the methods across blocks
// (the paper's Fig. 5e) with intervals built on Conover's post-hoc comparison.
// tests/study/test_statistics.cpp pins the numbers against R 4.2.
//
// Malformed input (empty samples, ragged tables, non-finite values, a confidence outside
// (0, 1)) is a programming error of the caller and throws std::invalid_argument.
#include <vector>

namespace habanero::study {

/// What a notched box shows: Tukey's five numbers (R: fivenum(x), which is also
/// boxplot.stats(x, coef = 0)$stats: the whiskers reach the minimum and maximum, no outliers
/// are singled out) and the notches around the median (R: boxplot.stats(x)$conf).
struct BoxStats {
  int n = 0;
  double min = 0.0;
  /// Tukey's hinges: the medians of the lower and upper halves of the sorted sample, each half
  /// including the median itself when n is odd.
  double lower_hinge = 0.0;
  double median = 0.0;
  double upper_hinge = 0.0;
  double max = 0.0;
  /// median ∓ 1.58 (upper_hinge − lower_hinge) / sqrt(n) (McGill, Tukey and Larsen 1978): two
  /// medians whose notches do not overlap differ at roughly the 95% level. Notches may reach
  /// beyond the hinges on small or skewed samples (R then warns and draws them anyway).
  double notch_low = 0.0;
  double notch_high = 0.0;
};

/// The box statistics of `values` (in any order). Throws std::invalid_argument when `values`
/// is empty or holds a non-finite value (R would drop NAs; here they are the caller's bug).
BoxStats box_stats(const std::vector<double>& values);

/// The Friedman rank summary of methods compared on the same blocks (the paper's Fig. 5e).
///
/// Intervals: method j's interval is average_ranks[j] ± critical_difference / 2, where
/// critical_difference is Conover's critical rank-sum difference at α = 1 − confidence
/// (automode::conover_survivors, as irace computes it) divided by the number of blocks, i.e.
/// expressed on average ranks. Conover's test declares methods i and j different exactly when
/// |R_i − R_j| > critical rank-sum difference, that is when their average ranks differ by more
/// than critical_difference, which is exactly when their intervals do not overlap (intervals
/// that only touch count as overlapping). The intervals are therefore comparison intervals for
/// the post-hoc test, not confidence intervals of each rank on its own; as in irace, the
/// post-hoc comparison is meaningful only when the Friedman test itself rejects (p_value <
/// 1 − confidence), which the caller should check or report.
struct RankSummary {
  /// Per method (column): its rank sum over the blocks divided by the number of blocks; rank 1
  /// is the lowest value of a block, ties share the average of their ranks.
  std::vector<double> average_ranks;
  /// Per method: average_ranks[j] ∓ critical_difference / 2; NaN when critical_difference is.
  std::vector<double> ci_low, ci_high;
  /// Tie-corrected Friedman chi-squared (R: friedman.test(table)$statistic); NaN when every
  /// block is entirely tied.
  double statistic = 0.0;
  int df = 0;  ///< methods − 1
  /// Upper tail of χ²(df) at the statistic; NaN when the statistic is (R reports NA).
  double p_value = 0.0;
  int blocks = 0;
  /// Conover's critical difference on average ranks (its rank-sum value / blocks). NaN when
  /// there is a single block or every block is entirely tied: no difference can be shown.
  double critical_difference = 0.0;
};

/// `table[block][method]`, lower is better (the convention of automode::CostTable). Throws
/// std::invalid_argument when the table is empty, ragged, has fewer than two methods or a
/// non-finite value, or when `confidence` is not in (0, 1).
RankSummary friedman_ranks(const std::vector<std::vector<double>>& table, double confidence = 0.95);

}  // namespace habanero::study
