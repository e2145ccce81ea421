#include "photochromic/kinetics.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "core/simd.h"

namespace habanero::photochromic {

namespace {

// rise(): ln 2 split as fdlibm's expm1 splits it (the high part has 21 trailing zero bits, so
// n · kLn2High is exact for the n < 64 used here) and the Taylor coefficients 1/k!, k = 2..13.
constexpr double kLn2High = 6.93147180369123816490e-01;
constexpr double kLn2Low = 1.90821492927058770002e-10;
constexpr double kInverseLn2 = 1.44269504088896338700e+00;
constexpr double kRiseSaturates = 40.0;  // 1 − e^{−40} = 1 − 4.2e-18 rounds to 1
constexpr std::array<double, 12> kTaylor = {
    1.0 / 2,          1.0 / 6,           1.0 / 24,           1.0 / 120,
    1.0 / 720,        1.0 / 5040,        1.0 / 40320,        1.0 / 362880,
    1.0 / 3628800,    1.0 / 39916800,    1.0 / 479001600,    1.0 / 6227020800};

#if defined(__x86_64__)
__attribute__((target("avx2"))) std::size_t rise_avx2(const double* z, double* out, std::size_t n) {
  const __m256d saturates = _mm256_set1_pd(kRiseSaturates);
  const __m256d one = _mm256_set1_pd(1.0);
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d x = _mm256_loadu_pd(z + k);
    const __m256d below = _mm256_cmp_pd(x, saturates, _CMP_LT_OQ);  // false for NaN too
    const __m256d safe = _mm256_blendv_pd(_mm256_setzero_pd(), x, below);
    const __m256d m = _mm256_round_pd(_mm256_mul_pd(safe, _mm256_set1_pd(kInverseLn2)),
                                      _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    const __m256d r = _mm256_sub_pd(_mm256_sub_pd(safe, _mm256_mul_pd(m, _mm256_set1_pd(kLn2High))),
                                    _mm256_mul_pd(m, _mm256_set1_pd(kLn2Low)));
    const __m256d s = _mm256_sub_pd(_mm256_setzero_pd(), r);
    __m256d p = _mm256_set1_pd(kTaylor[11]);
    for (int c = 10; c >= 0; --c) p = _mm256_add_pd(_mm256_mul_pd(p, s), _mm256_set1_pd(kTaylor[c]));
    const __m256d em = _mm256_add_pd(s, _mm256_mul_pd(_mm256_mul_pd(s, s), p));
    const __m256i exponent = _mm256_slli_epi64(
        _mm256_sub_epi64(_mm256_set1_epi64x(1023), _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(m))), 52);
    const __m256d scale = _mm256_castsi256_pd(exponent);
    const __m256d value = _mm256_sub_pd(_mm256_sub_pd(one, scale), _mm256_mul_pd(scale, em));
    _mm256_storeu_pd(out + k, _mm256_blendv_pd(one, value, below));
  }
  return k;
}
#endif

}  // namespace

double rise(double z) {
  if (!(z < kRiseSaturates)) return 1.0;
  const double m = std::nearbyint(z * kInverseLn2);
  const double r = (z - m * kLn2High) - m * kLn2Low;
  const double s = 0.0 - r;
  double p = kTaylor[11];
  for (int c = 10; c >= 0; --c) p = p * s + kTaylor[c];
  const double em = s + (s * s) * p;
  const double scale =
      std::bit_cast<double>(static_cast<std::uint64_t>(1023 - static_cast<std::int64_t>(m)) << 52);
  return (1.0 - scale) - scale * em;
}

void rise_batch(const double* z, double* out, std::size_t n) {
  std::size_t k = 0;
#if defined(__x86_64__)
  if (core::simd::avx2()) k = rise_avx2(z, out, n);
#endif
  for (; k < n; ++k) out[k] = rise(z[k]);
}

}  // namespace habanero::photochromic
