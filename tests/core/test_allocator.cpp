// core::keep_freed_memory(): what the habanero program sets first thing (core/allocator.h).
#include <gtest/gtest.h>

#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "core/allocator.h"

namespace {

TEST(Allocator, KeepFreedMemoryServesMegabyteBlocksFromTheHeap) {
  ASSERT_TRUE(habanero::core::keep_freed_memory());
#if defined(__GLIBC__)
  // A 4 MB block (a floor field's cell blocks are of this size) is no longer a mapping of its
  // own, which the C library would return to the system when freed...
  const auto mapped_before = mallinfo2().hblks;
  void* block = std::malloc(std::size_t{4} << 20);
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
