#include "hexframe/util/huge_pages.h"

#include <cstdint>
#include <cstdlib>
#include <initializer_list>
#include <limits>

#if defined(__linux__) && !defined(__EMSCRIPTEN__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/resource.h>
#endif

// The sanitizers bring their own allocator: glibc's knobs mean nothing there,
// and ASan refuses (by aborting) a block above its allocation cap.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HEXFRAME_SANITIZED_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define HEXFRAME_SANITIZED_ALLOCATOR 1
#endif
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

#if defined(__GLIBC__) && !defined(__EMSCRIPTEN__) && !defined(HEXFRAME_SANITIZED_ALLOCATOR)
namespace {

// Whether the address space or the data segment is capped (ulimit -v, -d):
// then the reserve would take from what the run may use.
bool memory_capped() {
  for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    struct rlimit r {};
    if (getrlimit(resource, &r) != 0 || r.rlim_cur != RLIM_INFINITY) return true;
  }
  return false;
}

}  // namespace
#endif

void set_batch_heap_policy() {
#if defined(__GLIBC__) && !defined(__EMSCRIPTEN__) && !defined(HEXFRAME_SANITIZED_ALLOCATOR)
  mallopt(M_MMAP_MAX, 0);
  // Above kHugeHeap, so freeing the reserve below keeps it in the heap.
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  if (memory_capped()) return;
  if (void* reserve = std::malloc(kHugeHeap)) {
    advise_huge_pages(reserve, kHugeHeap);
    std::free(reserve);
  }
#endif
}

}  // namespace hexframe
