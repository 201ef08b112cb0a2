// read_file / write_file_atomic: whole-file I/O with clear errors.
//
// read_file throws hexframe::Error naming the path when it does not exist, is
// a directory, or cannot be read. It reads the size stat reports in one call
// (then any bytes beyond it) into a buffer advised to use huge pages (see
// advise_huge_pages), so cost is one copy from the page cache, about disk
// speed when the file is cached. write_file_atomic writes to a temporary file
// in the same directory, flushes it, and renames it over `path`, so readers
// see either the old file or the complete new one, never a partial one; on
// failure the temporary is removed and Error is thrown.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace hexframe {

std::string read_file(const std::string& path);
void write_file_atomic(const std::string& path, const std::string& bytes);

// A consumer of output bytes, called with consecutive pieces of a file.
using ByteSink = std::function<void(const char* data, std::size_t n)>;

// write_file_atomic_from(path, produce): the same, for content that produce
// hands to its sink piece by piece (so a big file need not be built in
// memory first). An exception from produce removes the temporary and is
// rethrown; `path` is then untouched.
void write_file_atomic_from(const std::string& path, const std::function<void(const ByteSink&)>& produce);

// Lower-case extension without the dot ("msh", "mesh", "vtk"), "" if none.
std::string file_extension(const std::string& path);

// advise_huge_pages(p, n): asks the kernel to back the whole 2 MB pages inside
// [p, p + n) with transparent huge pages when they are first touched (Linux
// madvise MADV_HUGEPAGE; a no-op elsewhere, in wasm, and for n < 4 MB). Fresh
// memory is the main cost of reading a big binary file: each first touch of a
// 4 kB page is a page fault (about 2.6 ms per MB on this machine, against
// 0.06 ms per MB for a memcpy), and 2 MB pages take 512 times fewer faults.
// Advice only: failure is ignored, the contents and the results never change.
// reserve_huge(v, n): v.reserve(n), then that advice on the storage; call it
// before the first write into a large buffer (the file's bytes, node and
// element arrays). O(1) besides the allocation.
void advise_huge_pages(const void* p, std::size_t n);

template <class Buffer>
void reserve_huge(Buffer& buffer, std::size_t n) {
  buffer.reserve(n);
  advise_huge_pages(buffer.data(), buffer.capacity() * sizeof(*buffer.data()));
}

}  // namespace hexframe
