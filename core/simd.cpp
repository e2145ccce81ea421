#include "core/simd.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <string>

namespace habanero::core::simd {

namespace {

const char* environment_choice() { return std::getenv("HABANERO_SIMD"); }

bool cpu_and_environment_allow() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  const char* choice = environment_choice();
  if (choice != nullptr && std::strcmp(choice, "portable") == 0) return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

std::atomic<bool> allowed_by_caller{true};

}  // namespace

std::string environment_problem() {
  const char* choice = environment_choice();
  if (choice == nullptr || *choice == '\0' || std::strcmp(choice, "auto") == 0 ||
      std::strcmp(choice, "portable") == 0) {
    return "";
  }
  return std::string("environment variable HABANERO_SIMD='") + choice +
         "': must be 'auto' (the default: AVX2 where the CPU has it) or 'portable'";
}

bool avx2() {
  static const bool available = cpu_and_environment_allow();
  return available && allowed_by_caller.load(std::memory_order_relaxed);
}

void allow_avx2(bool allowed) { allowed_by_caller.store(allowed, std::memory_order_relaxed); }

}  // namespace habanero::core::simd
