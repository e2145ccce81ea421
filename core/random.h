#pragma once
// Seeded random streams. One master seed per run; each consumer gets a named sub-stream whose
// seed is a hash of (master seed, name), e.g. "robot/3/wheels", so that adding a consumer never
// shifts another's numbers and nothing depends on creation order. The generator is
// xoshiro256** (Blackman & Vigna 2018) seeded by SplitMix64: small, fast and portable, unlike
// std::default_random_engine or std::normal_distribution whose output is implementation-defined.
#include <cstdint>
#include <string_view>

namespace habanero::core {

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
std::uint64_t splitmix64(std::uint64_t x);

/// 64-bit FNV-1a hash of a byte string.
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t basis = 0xcbf29ce484222325ULL);

/// Standard normal quantile Φ⁻¹(p), p in (0, 1): Boost.Math's, exact to double precision.
double normal_quantile(double p);

class RandomStream {
 public:
  /// The stream called `name` of the run with master seed `seed`.
  RandomStream(std::uint64_t seed, std::string_view name);
  explicit RandomStream(std::uint64_t raw_seed);

  std::uint64_t next_u64();
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform integer in [0, n), n > 0, without modulo bias (Lemire's method).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal deviate (Box-Muller, the second value of each pair is kept).
  double gaussian();
  bool bernoulli(double p) { return uniform() < p; }

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace habanero::core
