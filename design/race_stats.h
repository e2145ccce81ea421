#pragma once
// The statistics of F-race (Birattari et al. 2002) as irace 3.5 applies them (R/race.R,
// aux2.friedman and aux_friedman): the Friedman test on a blocks × candidates table, Conover's
// post-hoc comparison against the best, and the paired Wilcoxon signed-rank test that replaces
// both when only two candidates are left.
//
// Tables are `table[block][candidate]`, lower is better; a block is an instance (a mission
// seed) on which every candidate was run. The numbers reproduce R's: friedman.test() and
// wilcox.test(paired = TRUE) with their defaults (exact distribution when there are fewer than
// 50 non-zero differences and no ties, else the normal approximation with continuity and tie
// corrections). tests/automode/test_race_stats.cpp pins them against R's published outputs.
//
// Malformed tables (empty, ragged, fewer than two candidates, non-finite values) are programming
// errors of the caller and throw std::invalid_argument naming the rule.
#include <vector>

namespace habanero::automode {

/// Blocks × candidates, lower is better.
using CostTable = std::vector<std::vector<double>>;

/// Ranks 1..n of `values`, ties given the average of the ranks they span (R's rank() default).
std::vector<double> average_ranks(const std::vector<double>& values);

struct FriedmanResult {
  /// Tie-corrected Friedman chi-squared: 12 Σ_j (R_j − n(k+1)/2)² / (n k (k+1) − Σ(t³−t)/(k−1)),
  /// t running over the sizes of the groups of tied values within each block.
  double statistic = 0.0;
  int df = 0;  ///< k − 1
  /// Upper tail of χ²(k−1) at the statistic. NaN when every block is entirely tied (the
  /// statistic is 0/0, as in R), which no caller may read as significant.
  double p_value = 0.0;
  std::vector<double> rank_sums;   ///< R_j, per candidate
  double sum_squared_ranks = 0.0;  ///< A = Σ r², over every block and candidate
  int blocks = 0;                  ///< n
};

/// R: friedman.test(table) (a matrix with blocks as rows). Throws std::invalid_argument on a
/// malformed table.
FriedmanResult friedman_test(const CostTable& table);

struct ConoverResult {
  /// Largest rank-sum difference from the best that is not significant:
  /// t_{1−α/2, (n−1)(k−1)} · sqrt(2 (n A − Σ R_j²) / ((n−1)(k−1))) (Conover, Practical
  /// Nonparametric Statistics, 3rd ed., 1999, pp. 369–371). NaN when n < 2 or when every block
  /// is entirely tied.
  double critical_difference = 0.0;
  int best = 0;  ///< candidate with the smallest rank sum (the first one on ties)
  /// Candidates whose rank sum exceeds the best's by no more than the critical difference, in
  /// increasing rank-sum order (ties in candidate order), the best first. Every candidate when
  /// the critical difference is NaN.
  std::vector<int> survivors;
};

/// Conover's comparison of every candidate with the best, as irace's aux2.friedman does it
/// (walking candidates in rank-sum order and stopping at the first significant difference).
/// `alpha` is 1 − confidence, in (0, 1).
ConoverResult conover_survivors(const FriedmanResult& friedman, double alpha);

struct WilcoxonOptions {
  /// Continuity correction of the normal approximation (R's `correct`, default TRUE).
  bool correct = true;
  /// -1: R's default (exact when fewer than 50 non-zero differences); 0: normal approximation;
  /// 1: exact when possible. The exact distribution is never used with ties or zero
  /// differences, as in R.
  int exact = -1;
};

struct WilcoxonResult {
  /// V: sum of the ranks of |x − y| over the positive differences (zeros dropped).
  double statistic = 0.0;
  /// Two-sided. NaN when every difference is zero (R gives NaN too).
  double p_value = 0.0;
  int nonzero = 0;     ///< differences left after dropping the zeros
  bool exact = false;  ///< whether the exact null distribution of V was used
  /// Hodges–Lehmann estimate of the location of x − y: median of the Walsh averages
  /// (d_i + d_j)/2, i ≤ j, over the non-zero differences. R reports exactly this in the exact
  /// case; in the normal case it reports the root of the corrected z statistic instead, which
  /// lies on the same side of 0 whenever the test is significant (both are monotone in the
  /// shift), the only use irace makes of it. NaN when every difference is zero.
  double pseudo_median = 0.0;
};

/// R: wilcox.test(x, y, paired = TRUE) with the given options (two-sided, mu = 0). Throws
/// std::invalid_argument unless x and y have the same non-zero length and finite values.
WilcoxonResult wilcoxon_signed_rank(const std::vector<double>& x, const std::vector<double>& y,
                                    const WilcoxonOptions& options = {});

/// One elimination test of an F-race over the candidates still alive (irace's aux_friedman).
struct RaceTestResult {
  /// Per candidate (column of the table): true if it stays in the race.
  std::vector<bool> survivors;
  bool dropped_any = false;
  /// The test's p-value: Friedman's with three or more candidates, Wilcoxon's with two (0 when
  /// irace skips the test because one candidate is no worse on every block).
  double p_value = 0.0;
  int best = 0;  ///< the column judged best by the test
};

/// With three or more candidates: Friedman; if p < 1 − confidence, Conover's post-hoc keeps the
/// candidates not significantly worse than the best. With two: if one is no worse than the other
/// on every block the other is dropped without a test (irace does this, even with ties);
/// otherwise the paired Wilcoxon test (R's defaults) drops the one whose pseudo-median
/// difference says it is worse, if p < 1 − confidence. Throws std::invalid_argument on a
/// malformed table or a confidence outside (0, 1).
RaceTestResult race_elimination_test(const CostTable& table, double confidence);

}  // namespace habanero::automode
