// Huge pages for big buffers, and the heap policy of hexframe's executables.
//
// advise_huge_pages(p, n): asks the kernel to back the whole 2 MB pages inside
// [p, p + n) with transparent huge pages when they are first touched (Linux
// madvise MADV_HUGEPAGE; a no-op elsewhere, in wasm, and for n < 4 MB). Fresh
// memory is the main cost of reading a big binary file: each first touch of a
// 4 kB page is a page fault (far dearer per byte than copying it), and 2 MB
// pages take 512 times fewer faults.
// Advice only: failure is ignored, the contents and the results never change.
// reserve_huge(v, n): v.reserve(n), then that advice on the storage; call it
// before the first write into a large buffer (the file's bytes, node and
// element arrays). O(1) besides the allocation.
//
// set_batch_heap_policy(): for an executable that runs one job and exits
// (the hexframe and hexframe-gmsh command lines; never the library, whose
// callers own their process), called first thing in main. With glibc:
// - Every block comes from the heap and freed memory stays there. glibc
//   served blocks above 32 MB with fresh mmaps and unmapped them on free,
//   so each large array of a run (file buffer, topology, copies of the
//   points, output bytes) was faulted in and zeroed again page by page.
//   Keeping freed memory costs a few MB of peak RSS.
// - The first kHugeHeap bytes of the heap are reserved (address space only)
//   and advised for huge pages: a 4 kB first touch is a page fault, and
//   polish's random reads over hundreds of MB miss the TLB less on 2 MB
//   pages (bench/results/experiments.md has what each of the two saved).
//   Untouched pages cost nothing; a run that outgrows the
//   reserve gets ordinary pages beyond it. No reserve when the address
//   space or data size is capped (ulimit -v, -d: it would count against
//   the cap).
// Elsewhere (other C libraries, wasm, sanitizer builds, whose allocator is
// their own) it does nothing. Results never change.
#pragma once

#include <cstddef>

namespace hexframe {

void advise_huge_pages(const void* p, std::size_t n);

template <class Buffer>
void reserve_huge(Buffer& buffer, std::size_t n) {
  buffer.reserve(n);
  advise_huge_pages(buffer.data(), buffer.capacity() * sizeof(*buffer.data()));
}

constexpr std::size_t kHugeHeap = std::size_t{1} << 30;

void set_batch_heap_policy();

}  // namespace hexframe
