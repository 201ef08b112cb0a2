// host_big_endian(): whether this machine stores multi-byte numbers most
// significant byte first, for the binary MSH and VTK paths, which compare it
// with the file's byte order. Computed by looking at the bytes of 1 (no
// platform macros); the compiler folds it to a constant.
#pragma once

#include <cstdint>
#include <cstring>

namespace hexframe {

inline bool host_big_endian() {
  const std::uint32_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

}  // namespace hexframe
