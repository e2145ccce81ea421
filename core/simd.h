#pragma once
// Run-time choice of the AVX2 code paths (x86-64 only). The hot loops of the camera and of the
// floor's kinetics have a portable version (SSE2, the x86-64 baseline Debian builds for) and an
// AVX2 version compiled with __attribute__((target("avx2"))), taken when the CPU has AVX2.
// Both give bit-identical results: the AVX2 versions do the same integer arithmetic, and the
// same float operations in the same order without fused multiply-adds, so a run's result does
// not depend on the CPU (tests compare the two paths on the same inputs).
//
// HABANERO_SIMD=portable in the environment (read once, at the first query) keeps every run on
// the portable paths, e.g. to compare timings; HABANERO_SIMD=auto (or unset, or empty) uses
// AVX2 where the CPU has it. Programs refuse any other value at start (environment_problem).
#include <string>

namespace habanero::core::simd {

/// What is wrong with HABANERO_SIMD (variable, value, accepted values), or "" if it is unset,
/// empty, "auto" or "portable".
std::string environment_problem();

/// True if the AVX2 paths run: the CPU has AVX2, HABANERO_SIMD is not "portable", and tests
/// have not switched them off.
bool avx2();

/// For tests and benchmarks: allow (true, the default) or forbid the AVX2 paths. Not meant to
/// be called while other threads render.
void allow_avx2(bool allowed);

}  // namespace habanero::core::simd
