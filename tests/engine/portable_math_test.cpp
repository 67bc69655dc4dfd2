// engine/portable_math.hpp against libm in double over dense sweeps.
//
// The bound asserted is 1 ulp between ours and libm's result. Why that is the right size: fdlibm's
// kernels are documented faithful (error < 1 ulp: the result is one of the two doubles bracketing the
// exact value) and so is glibc's libm for sin, cos, atan2, exp and log (its documented maximum is < 1 ulp on
// x86-64). Two faithful results of the same exact value are both among those two doubles, so they are
// equal or 1 ulp apart; 2 ulps apart would mean one of them is not faithful.
#include "engine/portable_math.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace declash::engine {
namespace {

// doubles between a and b, counted on the integer line of their bit patterns (0 when equal, +0 == -0)
std::uint64_t ulps_apart(double a, double b) {
  auto key = [](double v) {
    const auto bits = std::bit_cast<std::int64_t>(v);
    return bits < 0 ? std::numeric_limits<std::int64_t>::min() - bits : bits;
  };
  const std::int64_t ka = key(a), kb = key(b);
  return ka > kb ? static_cast<std::uint64_t>(ka) - static_cast<std::uint64_t>(kb)
                 : static_cast<std::uint64_t>(kb) - static_cast<std::uint64_t>(ka);
}

struct Worst {
  std::uint64_t ulps = 0;
  double at = 0.0;
  void see(std::uint64_t u, double x) {
    if (u > ulps) {
      ulps = u;
      at = x;
    }
  }
};

TEST(PortableMath, SinCosWithinOneUlpOfLibmOnDenseSweep) {
  // every angle the engine uses is in [0, pi] (half of a rotation angle, or the blend's); the sweep
  // covers far more, with the reduction's three rounds exercised near large multiples of pi/2
  Worst sin_worst, cos_worst;
  int checked = 0;
  auto check = [&](double x) {
    double s, c;
    portable::sin_cos(x, s, c);
    sin_worst.see(ulps_apart(s, std::sin(x)), x);
    cos_worst.see(ulps_apart(c, std::cos(x)), x);
    EXPECT_EQ(portable::sin(x), s);
    EXPECT_EQ(portable::cos(x), c);
    ++checked;
  };
  const int n = 400000;
  for (int i = 0; i <= n; ++i) check(-4.0 * M_PI + 8.0 * M_PI * i / n);  // dense, both signs, 4 turns
  for (int i = 0; i <= 20000; ++i) check(std::ldexp(1.0, -60 + i * 60 / 20000));  // tiny angles, up to 1 rad
  std::mt19937_64 rng(2901);
  std::uniform_real_distribution<double> wide(-1.0e6, 1.0e6);
  for (int i = 0; i < 100000; ++i) check(wide(rng));
  // next to multiples of pi/2, where the reduction cancels most bits
  for (int k = 1; k < 5000; ++k)
    for (int d = -3; d <= 3; ++d) check(std::nextafter(k * M_PI_2, d < 0 ? 0.0 : 1e300) + d * 1e-17 * k);
  EXPECT_LE(sin_worst.ulps, 1u) << "at x = " << sin_worst.at;
  EXPECT_LE(cos_worst.ulps, 1u) << "at x = " << cos_worst.at;
  EXPECT_GT(checked, 500000);
  // exact where the maths is exact
  EXPECT_EQ(portable::sin(0.0), 0.0);
  EXPECT_TRUE(std::signbit(portable::sin(-0.0)));
  EXPECT_EQ(portable::cos(0.0), 1.0);
  EXPECT_TRUE(std::isnan(portable::sin(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(portable::cos(std::numeric_limits<double>::quiet_NaN())));
}

TEST(PortableMath, Atan2WithinOneUlpOfLibmOnDenseSweep) {
  Worst worst;
  // every direction of the circle, at radii of several scales (quaternion parts are at most 1)
  const int n = 200000;
  for (double radius : {1.0, 1e-3, 1e-12, 7.5e5}) {
    for (int i = 0; i < n; ++i) {
      const double angle = -M_PI + 2.0 * M_PI * i / n;
      const double y = radius * std::sin(angle), x = radius * std::cos(angle);
      worst.see(ulps_apart(portable::atan2(y, x), std::atan2(y, x)), angle);
    }
  }
  // the engine's case: atan2(|v|, w) with w >= 0 of a unit quaternion, angles near 0 and near pi
  std::mt19937_64 rng(2902);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 200000; ++i) {
    const double s = std::ldexp(unit(rng), -(i % 50));
    const double w = std::sqrt(std::max(0.0, 1.0 - s * s));
    worst.see(ulps_apart(portable::atan2(s, w), std::atan2(s, w)), s);
    worst.see(ulps_apart(portable::atan2(w, s), std::atan2(w, s)), w);
  }
  EXPECT_LE(worst.ulps, 1u) << "at " << worst.at;
  // C's special values
  const double inf = std::numeric_limits<double>::infinity();
  for (double y : {0.0, -0.0, 1.0, -1.0, inf, -inf})
    for (double x : {0.0, -0.0, 1.0, -1.0, inf, -inf}) {
      const double ours = portable::atan2(y, x), ref = std::atan2(y, x);
      EXPECT_EQ(ours, ref) << "atan2(" << y << ", " << x << ")";
      EXPECT_EQ(std::signbit(ours), std::signbit(ref)) << "atan2(" << y << ", " << x << ")";
    }
  EXPECT_TRUE(std::isnan(portable::atan2(std::numeric_limits<double>::quiet_NaN(), 1.0)));
}

TEST(PortableMath, AtanWithinOneUlpOfLibmOnDenseSweep) {
  Worst worst;
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    const double x = std::ldexp(1.0, -40 + 80 * i / n) * (1.0 + double(i % 97) / 97.0);
    worst.see(ulps_apart(portable::atan(x), std::atan(x)), x);
    worst.see(ulps_apart(portable::atan(-x), std::atan(-x)), -x);
  }
  EXPECT_LE(worst.ulps, 1u) << "at " << worst.at;
}

TEST(PortableMath, ExpWithinOneUlpOfLibmOnDenseSweep) {
  // the generator's log-uniform draws need [-10, 10]; the sweep covers the whole normal range, each
  // reduction branch (|x| below ln2 / 2, below 3 ln2 / 2, beyond) and the subnormal results below -708
  Worst worst;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> wide(-745.0, 709.7), narrow(-2.0, 2.0);
  for (int i = 0; i < 300000; ++i) {
    const double x = i % 2 ? wide(rng) : narrow(rng);
    worst.see(ulps_apart(portable::exp(x), std::exp(x)), x);
  }
  for (double x : {0.0, -0.0, 1e-30, -1e-30, 0.34657359027997264, 1.0397207708399179, 709.78, -745.1})
    worst.see(ulps_apart(portable::exp(x), std::exp(x)), x);
  EXPECT_LE(worst.ulps, 1u) << "at " << worst.at;
  EXPECT_EQ(portable::exp(0.0), 1.0);
  EXPECT_EQ(portable::exp(710.0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(portable::exp(-746.0), 0.0);
  EXPECT_TRUE(std::isnan(portable::exp(std::numeric_limits<double>::quiet_NaN())));
}

TEST(PortableMath, LogWithinOneUlpOfLibmOnDenseSweep) {
  // mantissas across [1, 2) at exponents from the subnormals to the largest, and the |f| < 2^-20 branch
  Worst worst;
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> mantissa(1.0, 2.0);
  std::uniform_int_distribution<int> exponent(-1074, 1023);
  for (int i = 0; i < 300000; ++i) {
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    worst.see(ulps_apart(portable::log(x), std::log(x)), x);
  }
  for (int i = -2000; i <= 2000; ++i) {
    const double x = 1.0 + i * 0x1p-30;
    worst.see(ulps_apart(portable::log(x), std::log(x)), x);
    worst.see(ulps_apart(portable::log(2.0 * x), std::log(2.0 * x)), 2.0 * x);
  }
  for (double x : {std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min(),
                   std::numeric_limits<double>::max(), 0.5, 2.0, 10.0})
    worst.see(ulps_apart(portable::log(x), std::log(x)), x);
  EXPECT_LE(worst.ulps, 1u) << "at " << worst.at;
  EXPECT_EQ(portable::log(1.0), 0.0);
  EXPECT_EQ(portable::log(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(portable::log(-1.0)));
  EXPECT_EQ(portable::log(std::numeric_limits<double>::infinity()), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace declash::engine
