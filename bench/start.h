#pragma once
// What every benchmark checks first, as the habanero program does: HABANERO_SIMD must be unset,
// empty, "auto" or "portable" (core/simd.h).
#include <cstdio>
#include <string>

#include "core/simd.h"

namespace habanero::benchmark {

/// False, after printing "<program>: <problem>" to stderr, if HABANERO_SIMD has a value the
/// programs refuse; the caller then exits with 2.
inline bool environment_ok(const char* program) {
  const std::string problem = core::simd::environment_problem();
  if (problem.empty()) return true;
  std::fprintf(stderr, "%s: %s\n", program, problem.c_str());
  return false;
}

}  // namespace habanero::benchmark
