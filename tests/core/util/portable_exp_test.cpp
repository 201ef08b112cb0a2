// portable_exp and portable_log: within 2 ulp of the correctly rounded value
// (long double expl/logl rounded to double as the reference) over the whole
// range (normal results; polish calls exp on [-80, 0] and log on [1, 50],
// sampled densely); exact where the value is exact (exp(0), log(1), log of
// powers of two up to the split of ln2); special values as the C library.
#include "hexframe/util/portable_exp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "support/ulps.h"

namespace {

using hexframe::test::ulps_apart;

double reference_exp(double x) { return static_cast<double>(std::exp(static_cast<long double>(x))); }
double reference_log(double x) { return static_cast<double>(std::log(static_cast<long double>(x))); }

TEST(PortableExp, WithinTwoUlpOverTheNormalRange) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wide(-708.0, 709.0), polish(-80.0, 0.0);
  int exact = 0;
  for (int i = 0; i < 400000; ++i) {
    const double x = i % 2 ? wide(rng) : polish(rng);
    const double got = hexframe::portable_exp(x);
    ASSERT_LE(ulps_apart(got, reference_exp(x)), 2) << "x = " << x;
    exact += got == reference_exp(x);
  }
  EXPECT_GT(exact, 400000 * 7 / 10);
}

TEST(PortableExp, SpecialValues) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(hexframe::portable_exp(0.0), 1.0);
  EXPECT_EQ(hexframe::portable_exp(-inf), 0.0);
  EXPECT_EQ(hexframe::portable_exp(inf), inf);
  EXPECT_EQ(hexframe::portable_exp(710.0), inf);
  EXPECT_EQ(hexframe::portable_exp(-746.0), 0.0);
  EXPECT_TRUE(std::isnan(hexframe::portable_exp(std::nan(""))));
  // Near overflow and in the subnormal range the result stays close.
  EXPECT_LE(ulps_apart(hexframe::portable_exp(709.7), reference_exp(709.7)), 2);
  const double sub = hexframe::portable_exp(-740.0);
  EXPECT_GT(sub, 0.0);
  EXPECT_LE(std::abs(sub - reference_exp(-740.0)), 2 * std::numeric_limits<double>::denorm_min());
}

TEST(PortableLog, WithinTwoUlpOfTheCorrectlyRoundedLog) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> polish(1.0, 50.0), near_one(0.99, 1.01);
  int checked = 0;
  for (int i = 0; i < 400000; ++i) {
    double x = 0;
    if (i % 3 == 0) {
      x = polish(rng);
    } else if (i % 3 == 1) {
      x = near_one(rng);
    } else {
      std::uint64_t bits = rng() & 0x7fffffffffffffffull;  // any positive double
      std::memcpy(&x, &bits, 8);
      if (!std::isfinite(x) || x == 0) continue;
    }
    ASSERT_LE(ulps_apart(hexframe::portable_log(x), reference_log(x)), 2) << "x = " << x;
    ++checked;
  }
  EXPECT_GT(checked, 390000);
}

TEST(PortableLog, ExactValuesAndSpecialValues) {
  EXPECT_EQ(hexframe::portable_log(1.0), 0.0);
  EXPECT_EQ(hexframe::portable_log(2.0), reference_log(2.0));
  EXPECT_EQ(hexframe::portable_log(0.5), -reference_log(2.0));
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(hexframe::portable_log(0.0), -inf);
  EXPECT_EQ(hexframe::portable_log(inf), inf);
  EXPECT_TRUE(std::isnan(hexframe::portable_log(-1.0)));
  EXPECT_TRUE(std::isnan(hexframe::portable_log(std::nan(""))));
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_LE(ulps_apart(hexframe::portable_log(tiny), reference_log(tiny)), 2);
}

TEST(PortableExp, ExpOfLogRoundTrips) {
  // exp amplifies the log's last-bit error by |log x| (relative), so the
  // bound grows with it.
  for (double x : {1.0, 1.5, 3.0, 10.0, 45.0, 1e-300, 1e300}) {
    const double bound = 4.5e-16 * (2.0 + std::abs(std::log(x))) * x;
    EXPECT_LE(std::abs(hexframe::portable_exp(hexframe::portable_log(x)) - x), bound) << "x = " << x;
  }
}

}  // namespace
