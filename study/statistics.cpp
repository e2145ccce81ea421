#include "study/statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "design/race_stats.h"

namespace habanero::study {

namespace {

// R's fivenum() at its 1-based fractional position `d`: 0.5 (x[floor(d)] + x[ceiling(d)]),
// the same operations in the same order so that the results are R's to the last bit. A whole
// position reads x directly (0.5 (x + x) == x, short of overflow).
double fivenum_at(const std::vector<double>& sorted, double d) {
  const auto lo = static_cast<std::size_t>(std::floor(d)) - 1;
  const auto hi = static_cast<std::size_t>(std::ceil(d)) - 1;
  if (lo == hi) return sorted[lo];
  return 0.5 * (sorted[lo] + sorted[hi]);
}

}  // namespace

BoxStats box_stats(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("box statistics: the sample is empty");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::invalid_argument("box statistics: value " + std::to_string(i) + " is not finite");
    }
  }
  std::vector<double> x = values;
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  // R: n4 <- floor((n + 3)/2)/2; d <- c(1, n4, (n + 1)/2, n + 1 - n4, n)
  const double n4 = std::floor((n + 3.0) / 2.0) / 2.0;
  BoxStats s;
  s.n = static_cast<int>(x.size());
  s.min = x.front();
  s.lower_hinge = fivenum_at(x, n4);
  s.median = fivenum_at(x, (n + 1.0) / 2.0);
  s.upper_hinge = fivenum_at(x, n + 1.0 - n4);
  s.max = x.back();
  // R: stats[3L] + c(-1.58, 1.58) * iqr/sqrt(n), iqr <- diff(stats[c(2, 4)])
  const double iqr = s.upper_hinge - s.lower_hinge;
  const double root_n = std::sqrt(n);
  s.notch_low = s.median + (-1.58 * iqr) / root_n;
  s.notch_high = s.median + (1.58 * iqr) / root_n;
  return s;
}

RankSummary friedman_ranks(const std::vector<std::vector<double>>& table, double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("Friedman ranks: confidence = " + std::to_string(confidence) +
                                " out of range (0, 1)");
  }
  // Both throw std::invalid_argument on a malformed table.
  const automode::FriedmanResult friedman = automode::friedman_test(table);
  const automode::ConoverResult conover = automode::conover_survivors(friedman, 1.0 - confidence);

  RankSummary out;
  out.statistic = friedman.statistic;
  out.df = friedman.df;
  out.p_value = friedman.p_value;
  out.blocks = friedman.blocks;
  const double n = static_cast<double>(friedman.blocks);
  out.critical_difference = conover.critical_difference / n;  // NaN stays NaN
  const double half = out.critical_difference / 2.0;
  for (double rank_sum : friedman.rank_sums) {
    const double average = rank_sum / n;
    out.average_ranks.push_back(average);
    out.ci_low.push_back(average - half);
    out.ci_high.push_back(average + half);
  }
  return out;
}

}  // namespace habanero::study
