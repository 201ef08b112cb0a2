// set_batch_heap_policy (glibc): afterwards a 64 MB block comes from the heap,
// not from an mmap of its own, and the heap keeps at least the kHugeHeap
// reserve after the block is freed, so later arrays reuse faulted pages
// (none is made under ulimit -v or -d).
// reserve_huge reserves what it is asked for. Elsewhere the policy is a no-op
// and only reserve_huge is checked.
#include "hexframe/util/huge_pages.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/resource.h>
#endif

namespace {

using namespace hexframe;

TEST(HugePages, ReserveHugeReserves) {
  std::vector<double> v;
  reserve_huge(v, 1 << 20);
  EXPECT_GE(v.capacity(), 1u << 20);
  EXPECT_TRUE(v.empty());
  advise_huge_pages(nullptr, 1 << 30);  // ignored, as documented
}

#if defined(__GLIBC__)
TEST(HugePages, BatchPolicyServesLargeBlocksFromTheHeapAndKeepsIt) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizer's allocator stands in for glibc's";
#endif
  set_batch_heap_policy();
  const struct mallinfo2 before = mallinfo2();
  {
    std::vector<char> big(64u << 20);
    std::memset(big.data(), 1, big.size());
    const struct mallinfo2 during = mallinfo2();
    EXPECT_EQ(during.hblks, before.hblks) << "a 64 MB block got its own mmap";
    EXPECT_EQ(big[12345], 1);
  }
  const struct mallinfo2 after = mallinfo2();
  struct rlimit as {}, data {};
  const bool capped = getrlimit(RLIMIT_AS, &as) != 0 || as.rlim_cur != RLIM_INFINITY ||
                      getrlimit(RLIMIT_DATA, &data) != 0 || data.rlim_cur != RLIM_INFINITY;
  if (capped) {
    EXPECT_LT(after.arena, kHugeHeap) << "a reserve under a memory cap";
  } else {
    EXPECT_GE(after.arena, kHugeHeap) << "the reserve was trimmed";
  }
}
#endif

}  // namespace
