// ulps_apart(a, b): how many representable doubles lie between a and b (0
// when equal), for same-signed finite values: the accuracy measure of the
// portable libm tests (util/portable_cbrt.h, util/portable_exp.h).
#pragma once

#include <cstdint>
#include <cstring>

namespace hexframe::test {

inline std::int64_t ulps_apart(double a, double b) {
  std::int64_t ia = 0, ib = 0;
  std::memcpy(&ia, &a, 8);
  std::memcpy(&ib, &b, 8);
  return ia > ib ? ia - ib : ib - ia;
}

}  // namespace hexframe::test
