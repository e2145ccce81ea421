#include "design/race_stats.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace habanero::automode {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_table(const CostTable& table, const char* who) {
  if (table.empty()) throw std::invalid_argument(std::string(who) + ": the table has no blocks");
  const std::size_t k = table.front().size();
  if (k < 2) {
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(k) +
                                " candidate(s); at least 2 are needed");
  }
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (table[i].size() != k) {
      throw std::invalid_argument(std::string(who) + ": block " + std::to_string(i) + " has " +
                                  std::to_string(table[i].size()) + " values, block 0 has " +
                                  std::to_string(k));
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (!std::isfinite(table[i][j])) {
        throw std::invalid_argument(std::string(who) + ": value [" + std::to_string(i) + "][" +
                                    std::to_string(j) + "] is not finite");
      }
    }
  }
}

// Σ (t³ − t) over the groups of equal values, the tie term of the Friedman and Wilcoxon
// variances.
double tie_term(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  std::size_t i = 0;
  while (i < values.size()) {
    std::size_t j = i + 1;
    while (j < values.size() && values[j] == values[i]) ++j;
    const double t = static_cast<double>(j - i);
    sum += t * t * t - t;
    i = j;
  }
  return sum;
}

double median_of_sorted(const std::vector<double>& v) {
  const std::size_t n = v.size();
  if (n % 2 == 1) return v[n / 2];
  return 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// P(V <= q) for the signed-rank statistic of n untied, non-zero differences (R's psignrank):
// the number of subsets of {1..n} with sum <= q over 2^n. Counts stay exact in doubles up to
// 2^53, far above 2^49 (n < 50 is where R uses the exact distribution).
double signrank_cdf(double q, int n) {
  const int max_sum = n * (n + 1) / 2;
  const int upper = static_cast<int>(std::floor(q + 1e-7));
  if (upper < 0) return 0.0;
  if (upper >= max_sum) return 1.0;
  std::vector<double> counts(static_cast<std::size_t>(max_sum) + 1, 0.0);
  counts[0] = 1.0;
  for (int r = 1; r <= n; ++r) {
    for (int s = max_sum; s >= r; --s) counts[s] += counts[s - r];
  }
  double below = 0.0;
  for (int s = 0; s <= upper; ++s) below += counts[s];
  return below / std::ldexp(1.0, n);
}

}  // namespace

std::vector<double> average_ranks(const std::vector<double>& values) {
  const std::size_t n = values.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(n, 0.0);
  std::size_t i = 0;
  while (i < n) {
    std::size_t j = i + 1;
    while (j < n && values[order[j]] == values[order[i]]) ++j;
    // Positions i..j-1 hold ranks i+1..j; their average is (i + 1 + j) / 2.
    const double rank = 0.5 * static_cast<double>(i + 1 + j);
    for (std::size_t m = i; m < j; ++m) ranks[order[m]] = rank;
    i = j;
  }
  return ranks;
}

FriedmanResult friedman_test(const CostTable& table) {
  check_table(table, "Friedman test");
  const std::size_t k = table.front().size();
  const double n = static_cast<double>(table.size());
  const double kd = static_cast<double>(k);
  FriedmanResult result;
  result.blocks = static_cast<int>(table.size());
  result.df = static_cast<int>(k) - 1;
  result.rank_sums.assign(k, 0.0);
  double ties = 0.0;
  for (const auto& block : table) {
    const std::vector<double> r = average_ranks(block);
    for (std::size_t j = 0; j < k; ++j) {
      result.rank_sums[j] += r[j];
      result.sum_squared_ranks += r[j] * r[j];
    }
    ties += tie_term(block);
  }
  double spread = 0.0;
  for (double rj : result.rank_sums) {
    const double d = rj - n * (kd + 1.0) / 2.0;
    spread += d * d;
  }
  const double denominator = n * kd * (kd + 1.0) - ties / (kd - 1.0);
  // An all-tied table makes both numerator and denominator 0; R then reports NaN.
  if (!(denominator > 0.0)) {
    result.statistic = kNaN;
    result.p_value = kNaN;
    return result;
  }
  result.statistic = 12.0 * spread / denominator;
  const boost::math::chi_squared_distribution<double> chi2(kd - 1.0);
  result.p_value = boost::math::cdf(boost::math::complement(chi2, std::max(0.0, result.statistic)));
  return result;
}

ConoverResult conover_survivors(const FriedmanResult& friedman, double alpha) {
  if (!(alpha > 0.0 && alpha < 1.0)) {
    throw std::invalid_argument("Conover post-hoc: alpha = " + std::to_string(alpha) +
                                " out of range (0, 1)");
  }
  const std::vector<double>& rank_sums = friedman.rank_sums;
  const std::size_t k = rank_sums.size();
  if (k < 2) throw std::invalid_argument("Conover post-hoc: fewer than 2 candidates");
  std::vector<int> order(k);
  std::iota(order.begin(), order.end(), 0);
  // R's order() is stable: equal rank sums keep the candidates' order.
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return rank_sums[a] < rank_sums[b]; });
  ConoverResult result;
  result.best = order.front();

  const double n = static_cast<double>(friedman.blocks);
  const double df = (n - 1.0) * (static_cast<double>(k) - 1.0);
  double sum_sq_rank_sums = 0.0;
  for (double rj : rank_sums) sum_sq_rank_sums += rj * rj;
  const double variance_term = n * friedman.sum_squared_ranks - sum_sq_rank_sums;
  if (df > 0.0 && variance_term > 0.0) {
    const boost::math::students_t_distribution<double> t(df);
    result.critical_difference =
        boost::math::quantile(t, 1.0 - alpha / 2.0) * std::sqrt(2.0 * variance_term / df);
  } else {
    result.critical_difference = kNaN;
  }
  result.survivors.push_back(order.front());
  for (std::size_t m = 1; m < k; ++m) {
    const int j = order[m];
    // Written so that a NaN difference keeps everyone: nothing can be shown worse.
    if (std::abs(rank_sums[j] - rank_sums[order.front()]) > result.critical_difference) break;
    result.survivors.push_back(j);
  }
  return result;
}

WilcoxonResult wilcoxon_signed_rank(const std::vector<double>& x, const std::vector<double>& y,
                                    const WilcoxonOptions& options) {
  if (x.empty() || x.size() != y.size()) {
    throw std::invalid_argument("Wilcoxon test: samples of sizes " + std::to_string(x.size()) +
                                " and " + std::to_string(y.size()) +
                                "; paired samples of equal, non-zero size are needed");
  }
  std::vector<double> d;
  d.reserve(x.size());
  bool zeroes = false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      throw std::invalid_argument("Wilcoxon test: pair " + std::to_string(i) + " is not finite");
    }
    const double di = x[i] - y[i];
    if (di == 0.0) {
      zeroes = true;
    } else {
      d.push_back(di);
    }
  }
  WilcoxonResult result;
  const int n = static_cast<int>(d.size());
  result.nonzero = n;
  if (n == 0) {
    result.statistic = 0.0;
    result.p_value = kNaN;
    result.pseudo_median = kNaN;
    return result;
  }
  std::vector<double> magnitude(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) magnitude[i] = std::abs(d[i]);
  const std::vector<double> r = average_ranks(magnitude);
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i] > 0.0) result.statistic += r[i];
  }
  const double tie_sum = tie_term(r);
  const bool ties = tie_sum > 0.0;
  const bool want_exact = options.exact < 0 ? n < 50 : options.exact > 0;
  const double nd = static_cast<double>(n);
  const double centre = nd * (nd + 1.0) / 4.0;
  if (want_exact && !ties && !zeroes) {
    result.exact = true;
    const double v = result.statistic;
    const double tail = v > centre ? 1.0 - signrank_cdf(v - 1.0, n) : signrank_cdf(v, n);
    result.p_value = std::min(1.0, 2.0 * tail);
  } else {
    const double z0 = result.statistic - centre;
    const double sigma = std::sqrt(nd * (nd + 1.0) * (2.0 * nd + 1.0) / 24.0 - tie_sum / 48.0);
    const double correction = options.correct ? (z0 > 0.0 ? 0.5 : (z0 < 0.0 ? -0.5 : 0.0)) : 0.0;
    const double z = (z0 - correction) / sigma;
    const boost::math::normal_distribution<double> normal;
    result.p_value = 2.0 * std::min(boost::math::cdf(normal, z),
                                    boost::math::cdf(boost::math::complement(normal, z)));
  }
  std::vector<double> walsh;
  walsh.reserve(d.size() * (d.size() + 1) / 2);
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (std::size_t j = i; j < d.size(); ++j) walsh.push_back(0.5 * (d[i] + d[j]));
  }
  std::sort(walsh.begin(), walsh.end());
  result.pseudo_median = median_of_sorted(walsh);
  return result;
}

RaceTestResult race_elimination_test(const CostTable& table, double confidence) {
  check_table(table, "race test");
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("race test: confidence = " + std::to_string(confidence) +
                                " out of range (0, 1)");
  }
  const double alpha = 1.0 - confidence;
  const std::size_t k = table.front().size();
  RaceTestResult result;
  result.survivors.assign(k, true);
  if (k == 2) {
    std::vector<double> v1(table.size()), v2(table.size());
    bool first_no_worse = true, second_no_worse = true;
    for (std::size_t i = 0; i < table.size(); ++i) {
      v1[i] = table[i][0];
      v2[i] = table[i][1];
      first_no_worse = first_no_worse && v1[i] <= v2[i];
      second_no_worse = second_no_worse && v2[i] <= v1[i];
    }
    int best = 0;
    result.dropped_any = true;
    result.p_value = 0.0;
    if (first_no_worse) {
      best = 0;
    } else if (second_no_worse) {
      best = 1;
    } else {
      const WilcoxonResult w = wilcoxon_signed_rank(v1, v2);
      best = w.pseudo_median <= 0.0 ? 0 : 1;
      result.p_value = w.p_value;
      if (!(w.p_value < alpha)) result.dropped_any = false;
    }
    result.best = best;
    if (result.dropped_any) result.survivors[1 - best] = false;
    return result;
  }
  const FriedmanResult friedman = friedman_test(table);
  result.p_value = friedman.p_value;
  const ConoverResult conover = conover_survivors(friedman, alpha);
  result.best = conover.best;
  // NaN (an all-tied table) is never significant.
  if (friedman.p_value < alpha) {
    result.survivors.assign(k, false);
    for (int j : conover.survivors) result.survivors[j] = true;
    result.dropped_any = conover.survivors.size() < k;
  }
  return result;
}

}  // namespace habanero::automode
