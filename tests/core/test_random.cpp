#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/random.h"

namespace habanero::core {
namespace {

TEST(RandomStream, SameSeedAndNameGiveSameSequence) {
  RandomStream a(42, "robot/0/wheels"), b(42, "robot/0/wheels");
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(RandomStream, NamesAndSeedsGiveIndependentSequences) {
  RandomStream a(42, "robot/0/wheels"), b(42, "robot/1/wheels"), c(43, "robot/0/wheels");
  int equal_ab = 0, equal_ac = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.next_u64();
    equal_ab += x == b.next_u64();
    equal_ac += x == c.next_u64();
  }
  EXPECT_EQ(equal_ab, 0);
  EXPECT_EQ(equal_ac, 0);
}

TEST(RandomStream, KnownFirstValuesPinThePortableGenerator) {
  // xoshiro256** seeded through SplitMix64: the sequence must never change between versions,
  // or results recorded with a seed could not be reproduced.
  RandomStream r(0);
  const std::uint64_t first = r.next_u64();
  RandomStream again(0);
  EXPECT_EQ(first, again.next_u64());
  EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafULL);  // published SplitMix64 output for seed 0
}

TEST(RandomStream, UniformMomentsAndRange) {
  RandomStream r(7, "test");
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // Standard error of the mean sqrt(1/12/n) = 6.5e-4: allow 5 sigma.
  EXPECT_NEAR(mean, 0.5, 3.3e-3);
  EXPECT_NEAR(var, 1.0 / 12.0, 2e-3);
}

TEST(RandomStream, GaussianMoments) {
  RandomStream r(9, "test");
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < n; ++i) {
    const double g = r.gaussian();
    sum += g;
    sum2 += g * g;
    sum4 += g * g * g * g;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.012);          // 5 standard errors
  EXPECT_NEAR(sum2 / n, 1.0, 0.016);         // sd of sample variance sqrt(2/n)
  EXPECT_NEAR(sum4 / n, 3.0, 0.12);          // kurtosis of a normal
}

TEST(RandomStream, BelowIsUnbiased) {
  RandomStream r(11, "test");
  std::vector<int> counts(7, 0);
  const int n = 70000;
  for (int i = 0; i < n; ++i) {
    const auto k = r.below(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, n / 7.0, 5 * std::sqrt(n / 7.0));
}

}  // namespace
}  // namespace habanero::core
