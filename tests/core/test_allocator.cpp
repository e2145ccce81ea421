// core::keep_freed_memory(): what the habanero program sets first thing (core/allocator.h).
#include <gtest/gtest.h>

#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "core/allocator.h"

namespace {

TEST(Allocator, KeepFreedMemoryServesMegabyteBlocksFromTheHeap) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the address sanitizer's allocator replaces glibc's (mallopt is refused)";
#endif
  ASSERT_TRUE(habanero::core::keep_freed_memory());
#if defined(__GLIBC__)
  // A 24 MB block (a floor field's cell blocks reach a few MB; glibc's own adjustment of the
  // threshold could have moved it only after freeing a mapped block at least this large, which
  // nothing in this test program does) is no longer a mapping of its own, which the C library
  // would return to the system when freed...
  const auto mapped_before = mallinfo2().hblks;
  void* block = std::malloc(std::size_t{24} << 20);
  ASSERT_NE(block, nullptr);
  EXPECT_EQ(mallinfo2().hblks, mapped_before);
  // ... and freeing it keeps the memory: the heap does not shrink.
  const auto heap_before = mallinfo2().arena;
  std::free(block);
  EXPECT_EQ(mallinfo2().arena, heap_before);
#else
  GTEST_SKIP() << "only glibc's allocator is tuned";
#endif
}

}  // namespace
