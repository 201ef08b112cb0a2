// portable_cbrt: within 1 ulp of the correctly rounded cube root (the long
// double cbrtl rounded to double as the reference) on random doubles of every
// magnitude, subnormals included; exact on exact cubes; sign, zeros,
// infinities and NaN as std::cbrt gives them.
#include "hexframe/util/portable_cbrt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "support/ulps.h"

namespace {

using hexframe::test::ulps_apart;

TEST(PortableCbrt, WithinOneUlpOfTheCorrectlyRoundedRoot) {
  std::mt19937_64 rng(5);
  int checked = 0, exact = 0;
  for (int i = 0; i < 200000; ++i) {
    std::uint64_t bits = rng();
    double x = 0;
    std::memcpy(&x, &bits, 8);
    if (!std::isfinite(x) || x == 0) continue;
    const double reference = static_cast<double>(std::cbrt(static_cast<long double>(x)));
    const double got = hexframe::portable_cbrt(x);
    ASSERT_LE(ulps_apart(got, reference), 1) << "x = " << x;
    ++checked;
    exact += got == reference;
  }
  EXPECT_GT(checked, 190000);
  EXPECT_GT(exact, checked * 8 / 10);  // measured: 89% exact
}

TEST(PortableCbrt, ExactCubesAndSpecialValues) {
  for (double r : {1.0, 2.0, 3.0, 0.5, 1.5, 10.0, 0.25, 1024.0, 7.0}) {
    EXPECT_EQ(hexframe::portable_cbrt(r * r * r), r);
    EXPECT_EQ(hexframe::portable_cbrt(-r * r * r), -r);
  }
  EXPECT_EQ(hexframe::portable_cbrt(0.0), 0.0);
  EXPECT_TRUE(std::signbit(hexframe::portable_cbrt(-0.0)));
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(hexframe::portable_cbrt(inf), inf);
  EXPECT_EQ(hexframe::portable_cbrt(-inf), -inf);
  EXPECT_TRUE(std::isnan(hexframe::portable_cbrt(std::nan(""))));
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_LE(ulps_apart(hexframe::portable_cbrt(tiny), static_cast<double>(std::cbrt(static_cast<long double>(tiny)))), 1);
}

}  // namespace
