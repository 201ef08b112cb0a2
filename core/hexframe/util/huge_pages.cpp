#include "hexframe/util/huge_pages.h"

#include <cstdint>
#include <cstdlib>
#include <limits>

#if defined(__linux__) && !defined(__EMSCRIPTEN__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace hexframe {

void advise_huge_pages(const void* p, std::size_t n) {
#if defined(__linux__) && !defined(__EMSCRIPTEN__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  if (p == nullptr || n < 2 * kHuge) return;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + n) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)n;
#endif
}

void set_batch_heap_policy() {
#if defined(__GLIBC__) && !defined(__EMSCRIPTEN__)
  mallopt(M_MMAP_MAX, 0);
  // Above kHugeHeap, so freeing the reserve below keeps it in the heap.
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  if (void* reserve = std::malloc(kHugeHeap)) {
    advise_huge_pages(reserve, kHugeHeap);
    std::free(reserve);
  }
#endif
}

}  // namespace hexframe
