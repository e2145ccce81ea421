#include "core/simd.h"

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace habanero::core::simd {

namespace {

bool cpu_and_environment_allow() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  const char* choice = std::getenv("HABANERO_SIMD");
  if (choice != nullptr && std::strcmp(choice, "portable") == 0) return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

std::atomic<bool> allowed_by_caller{true};

}  // namespace

bool avx2() {
  static const bool available = cpu_and_environment_allow();
  return available && allowed_by_caller.load(std::memory_order_relaxed);
}

void allow_avx2(bool allowed) { allowed_by_caller.store(allowed, std::memory_order_relaxed); }

}  // namespace habanero::core::simd
