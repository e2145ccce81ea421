#pragma once
// Exact evolution of one pigment population under constant UV irradiance (docs/sources.md §3).
//
// For a population with coloured fraction x and colourable fraction c (fractions of the cell's
// whole pigment), photo-colouring rate k_uv, thermal fading rate k and fatigue β:
//
//     d/dt [x, c] = M [x, c],   M = [ −(k_uv + k)   k_uv  ]
//                                   [   β k_uv     −β k_uv ]
//
// a linear system with constant coefficients while the irradiance is constant, so a step of any
// length is exact: [x, c](t + Δt) = e^{M Δt} [x, c](t). Cases:
//   dark (k_uv = 0):   x e^{−k Δt}, c unchanged — what the field evaluates lazily at read time;
//   no fatigue (β = 0): x_pss + (x − x_pss) e^{−(k_uv + k) Δt}, x_pss = c k_uv / (k_uv + k);
//   fatigue:           Putzer's formula e^{MΔt} = e^{λ₁Δt} I + φ (M − λ₁ I), φ = (e^{λ₂Δt} −
//                      e^{λ₁Δt}) / (λ₂ − λ₁), with λ₁ < λ₂ <= 0 the eigenvalues of M.
// Every term is written as a sum of non-negative parts (expm1 for 1 − e^{−z}, the small
// eigenvalue as det M / λ₁), so the result keeps full relative precision even for tiny doses
// and tiny β. Templated on the scalar so a calibration can differentiate it (Ceres jets).
#include <cmath>
#include <cstddef>

namespace habanero::photochromic {

template <typename T>
struct PopulationStateT {
  T coloured;    ///< coloured fraction of the cell's pigment held by this population
  T colourable;  ///< fraction of the cell's pigment in this population still able to colour
};
using PopulationState = PopulationStateT<double>;

/// The lit piece without fatigue, given rise = 1 − e^{−(k_uv + k_th) Δt} (>= 0):
/// x_pss + (x − x_pss) e^{−(k_uv + k_th) Δt}, x_pss = c k_uv / (k_uv + k_th), as a sum of
/// non-negative parts. evolve_population() computes the rise itself; a caller that updates
/// many cells over one Δt may combine it from per-rate rises (see combined_rise).
template <typename T>
PopulationStateT<T> lit_without_fatigue(const PopulationStateT<T>& s, const T& k_uv,
                                        const T& k_th, const T& rise) {
  const T decay = T(1) - rise;
  return {s.coloured * decay + (k_uv * s.colourable / (k_uv + k_th)) * rise, s.colourable};
}

/// 1 − e^{−z} = −expm1(−z) for z >= 0 (a NaN or z >= 40 gives 1, as do the doubles there):
/// the photo-colouring rise the field applies per lit cell. Within 1 ulp of −std::expm1(−z)
/// (test), by additions, multiplications and one rounding only (z = n ln 2 + r with fdlibm's
/// split ln 2, expm1(−r) by its Taylor polynomial to degree 13 for |r| <= ln 2 / 2, then
/// (1 − 2^−n) − 2^−n expm1(−r)), so that rise_batch()'s AVX2 path gives the same bits as this
/// and a result does not depend on the CPU (glibc's expm1 is scalar and its last bit may differ
/// between builds).
double rise(double z);
/// out[k] = rise(z[k]) for k < n: 4 at a time with AVX2 where the CPU has it (core/simd.h),
/// the same bits as rise().
void rise_batch(const double* z, double* out, std::size_t n);

/// 1 − e^{−(a + b) Δt} from r_a = 1 − e^{−a Δt} and r_b = 1 − e^{−b Δt}: r_a + (1 − r_a) r_b,
/// every term >= 0, so with r = −expm1(−k Δt) it keeps full relative precision.
template <typename T>
T combined_rise(const T& rise_a, const T& rise_b) {
  return rise_a + (T(1) - rise_a) * rise_b;
}

/// State of a population after `dt` seconds under photo-colouring rate `k_uv` (1/s), thermal
/// fading rate `k_th` (1/s, > 0) and fatigue `beta` (colourable pigment lost per conversion).
template <typename T>
PopulationStateT<T> evolve_population(const PopulationStateT<T>& s, const T& k_uv, const T& k_th,
                                      const T& beta, double dt) {
  using std::exp;
  using std::expm1;
  using std::sqrt;
  if (!(k_uv > T(0))) {
    // Dark: thermal reversion only; no conversions, so no fatigue.
    return {s.coloured * exp(-k_th * dt), s.colourable};
  }
  const T a = k_uv + k_th;
  const T b = beta * k_uv;
  if (!(b > T(0))) {
    // One transcendental call: rise = 1 − e^{−a dt} (exact for short steps), decay = 1 − rise.
    return lit_without_fatigue(s, k_uv, k_th, T(-expm1(-a * dt)));
  }
  // Eigenvalues of M: −(a + b)/2 ± q, q = sqrt(((a − b)/2)^2 + b k_uv) >= (a − b)/2 = h > 0
  // (a − b = k_th + (1 − β) k_uv >= k_th > 0), so they are real and distinct.
  const T h = (a - b) / 2.0;
  const T q = sqrt(h * h + b * k_uv);
  const T lambda1 = -(a + b) / 2.0 - q;    // fast mode, < 0
  const T lambda2 = (b * k_th) / lambda1;  // slow mode: λ₁λ₂ = det M = β k_uv k_th
  const T e1 = exp(lambda1 * dt);
  const T phi = -exp(lambda2 * dt) * expm1(-2.0 * q * dt) / (2.0 * q);  // λ₂ − λ₁ = 2q
  // M − λ₁ I; −a − λ₁ = q − h = b k_uv / (q + h) and −b − λ₁ = h + q, all entries >= 0.
  const T m00 = b * k_uv / (q + h);
  const T m11 = h + q;
  return {e1 * s.coloured + phi * (m00 * s.coloured + k_uv * s.colourable),
          e1 * s.colourable + phi * (b * s.coloured + m11 * s.colourable)};
}

}  // namespace habanero::photochromic
