#include "engine/portable_math.hpp"

#include <bit>
#include <cstdint>
#include <limits>

// Transcribed from FreeBSD msun (lib/msun/src: k_sin.c, k_cos.c, e_rem_pio2.c, s_atan.c, e_atan2.c),
// Copyright (C) 1993 by Sun Microsystems, Inc.: "Permission to use, copy, modify, and distribute this
// software is freely granted, provided that this notice is preserved." Only the medium-size reduction
// of e_rem_pio2.c is kept (the engine's arguments are small); the coefficients are fdlibm's own.

namespace declash::engine::portable {
namespace {

// biased exponent of x
int exponent_of(double x) { return static_cast<int>((std::bit_cast<std::uint64_t>(x) >> 52) & 0x7ff); }

// sin(x + y) on [-pi/4, pi/4], y the tail of x (|y| < ulp(x) / 2)
double kernel_sin(double x, double y) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double z = x * x;
  const double w = z * z;
  const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const double v = z * x;
  if (y == 0.0) return x + v * (S1 + z * r);
  return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

// cos(x + y) on [-pi/4, pi/4]
double kernel_cos(double x, double y) {
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x;
  double w = z * z;
  const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z;
  w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + (z * r - x * y));
}

// x = n * pi/2 + (y0 + y1), |y0 + y1| <= pi/4 (about); returns n mod 4
int reduce_pio2(double x, double& y0, double& y1) {
  constexpr double invpio2 = 6.36619772367581382433e-01;
  constexpr double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11;
  constexpr double pio2_2 = 6.07710050630396597660e-11, pio2_2t = 2.02226624879595063154e-21;
  constexpr double pio2_3 = 2.02226624871116645580e-21, pio2_3t = 8.47842766036889956997e-32;
  constexpr double round_shift = 0x1.8p52;  // adding and removing it rounds to the nearest integer
  const double fn = (x * invpio2 + round_shift) - round_shift;
  const int n = static_cast<int>(static_cast<std::int64_t>(fn) & 3);
  double r = x - fn * pio2_1;
  double w = fn * pio2_1t;  // first round, good to 85 bits
  const int ex = exponent_of(x);
  y0 = r - w;
  if (ex - exponent_of(y0) > 16) {
    // cancellation: second round, good to 118 bits
    double t = r;
    w = fn * pio2_2;
    r = t - w;
    w = fn * pio2_2t - ((t - r) - w);
    y0 = r - w;
    if (ex - exponent_of(y0) > 49) {
      // third round, 151 bits: covers every double below 2^20 pi/2
      t = r;
      w = fn * pio2_3;
      r = t - w;
      w = fn * pio2_3t - ((t - r) - w);
      y0 = r - w;
    }
  }
  y1 = (r - y0) - w;
  return n;
}

}  // namespace

void sin_cos(double x, double& sin_x, double& cos_x) {
  if (!(x - x == 0.0)) {  // NaN or infinite
    sin_x = cos_x = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  if (x < 0x1p-27 && x > -0x1p-27) {
    // sin x = x and cos x = 1 to within rounding (and sin keeps the sign of a zero), as in fdlibm
    sin_x = x;
    cos_x = 1.0;
    return;
  }
  double y0 = x, y1 = 0.0;
  int n = 0;
  // |x| <= pi/4 (0x3fe921fb54442d18): no reduction, so small angles keep every bit
  if (!(x <= 0.7853981633974483 && x >= -0.7853981633974483)) n = reduce_pio2(x, y0, y1);
  const double s = kernel_sin(y0, y1);
  const double c = kernel_cos(y0, y1);
  switch (n) {
    case 0: sin_x = s; cos_x = c; break;
    case 1: sin_x = c; cos_x = -s; break;
    case 2: sin_x = -s; cos_x = -c; break;
    default: sin_x = -c; cos_x = s; break;
  }
}

double sin(double x) {
  double s, c;
  sin_cos(x, s, c);
  return s;
}

double cos(double x) {
  double s, c;
  sin_cos(x, s, c);
  return c;
}

double atan(double x) {
  constexpr double atanhi[4] = {4.63647609000806093515e-01, 7.85398163397448278999e-01, 9.82793723247329054082e-01,
                                1.57079632679489655800e+00};
  constexpr double atanlo[4] = {2.26987774529616870924e-17, 3.06161699786838301793e-17, 1.39033110312309984516e-17,
                                6.12323399573676603587e-17};
  constexpr double aT[11] = {3.33333333333329318027e-01,  -1.99999999998764832476e-01, 1.42857142725034663711e-01,
                             -1.11111104054623557880e-01, 9.09088713343650656196e-02,  -7.69187620504482999495e-02,
                             6.66107313738753120669e-02,  -5.83357013379057348645e-02, 4.97687799461593236017e-02,
                             -3.65315727442169155270e-02, 1.62858201153657823623e-02};
  if (x != x) return x;
  const bool negative = std::bit_cast<std::uint64_t>(x) >> 63;
  const double a = negative ? -x : x;
  if (a >= 0x1p66) return negative ? -(atanhi[3] + atanlo[3]) : atanhi[3] + atanlo[3];
  int id = -1;
  double t = x;
  if (a >= 0.4375) {
    if (a < 1.1875) {
      if (a < 0.6875) {
        id = 0;
        t = (2.0 * a - 1.0) / (2.0 + a);
      } else {
        id = 1;
        t = (a - 1.0) / (a + 1.0);
      }
    } else if (a < 2.4375) {
      id = 2;
      t = (a - 1.5) / (1.0 + 1.5 * a);
    } else {
      id = 3;
      t = -1.0 / a;
    }
  } else if (a < 0x1p-27) {
    return x;  // atan(x) = x to within rounding
  }
  const double z = t * t;
  const double w = z * z;
  // odd and even halves of the polynomial, summed separately as fdlibm does
  const double s1 = z * (aT[0] + w * (aT[2] + w * (aT[4] + w * (aT[6] + w * (aT[8] + w * aT[10])))));
  const double s2 = w * (aT[1] + w * (aT[3] + w * (aT[5] + w * (aT[7] + w * aT[9]))));
  if (id < 0) return t - t * (s1 + s2);
  const double r = atanhi[id] - ((t * (s1 + s2) - atanlo[id]) - t);
  return negative ? -r : r;
}

double atan2(double y, double x) {
  constexpr double pi_o_4 = 7.8539816339744827900e-01, pi_o_2 = 1.5707963267948965580e+00,
                   pi = 3.1415926535897931160e+00, pi_lo = 1.2246467991473531772e-16;
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (x != x || y != y) return x + y;
  if (x == 1.0) return atan(y);
  const bool y_negative = std::bit_cast<std::uint64_t>(y) >> 63;
  const bool x_negative = std::bit_cast<std::uint64_t>(x) >> 63;
  // quadrant code: 2 * sign(x) + sign(y)
  const int m = (x_negative ? 2 : 0) | (y_negative ? 1 : 0);
  if (y == 0.0) {
    switch (m) {
      case 0:
      case 1: return y;  // atan(+-0, +anything) = +-0
      case 2: return pi;
      default: return -pi;
    }
  }
  if (x == 0.0) return y_negative ? -pi_o_2 : pi_o_2;
  if (x == inf || x == -inf) {
    if (y == inf || y == -inf) {
      switch (m) {
        case 0: return pi_o_4;
        case 1: return -pi_o_4;
        case 2: return 3.0 * pi_o_4;
        default: return -3.0 * pi_o_4;
      }
    }
    switch (m) {
      case 0: return 0.0;
      case 1: return -0.0;
      case 2: return pi;
      default: return -pi;
    }
  }
  if (y == inf || y == -inf) return y_negative ? -pi_o_2 : pi_o_2;
  // |y / x| beyond 2^60 or below 2^-60: the quotient would lose the answer's low bits
  const int k = exponent_of(y) - exponent_of(x);
  double z;
  int quadrant = m;
  if (k > 60) {
    z = pi_o_2 + 0.5 * pi_lo;
    quadrant &= 1;
  } else if (x_negative && k < -60) {
    z = 0.0;
  } else {
    const double q = y / x;
    z = atan(q < 0.0 ? -q : q);
  }
  switch (quadrant) {
    case 0: return z;
    case 1: return -z;
    case 2: return pi - (z - pi_lo);
    default: return (z - pi_lo) - pi;
  }
}

double exp(double x) {
  constexpr double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10,
                   invln2 = 1.44269504088896338700e+00;
  constexpr double P1 = 1.66666666666666019037e-01, P2 = -2.77777777770155933842e-03,
                   P3 = 6.61375632143793436117e-05, P4 = -1.65339022054652515390e-06,
                   P5 = 4.13813679705723846039e-08;
  if (x != x) return x;
  if (x > 7.09782712893383973096e+02) return std::numeric_limits<double>::infinity();
  if (x < -7.45133219101941108420e+02) return 0.0;
  const double a = x < 0.0 ? -x : x;
  if (a < 0x1p-28) return 1.0 + x;
  // x = k ln2 + (hi - lo), |hi - lo| <= ln2 / 2
  int k = 0;
  double hi = x, lo = 0.0;
  if (a > 0.5 * 0.6931471805599453) {
    if (a < 1.5 * 0.6931471805599453) {
      k = x < 0.0 ? -1 : 1;
      hi = x < 0.0 ? x + ln2_hi : x - ln2_hi;
      lo = x < 0.0 ? -ln2_lo : ln2_lo;
    } else {
      k = static_cast<int>(invln2 * x + (x < 0.0 ? -0.5 : 0.5));  // truncation: rounds to nearest
      const double t = k;
      hi = x - t * ln2_hi;  // exact: ln2_hi has 32 bits, |k| < 1100
      lo = t * ln2_lo;
    }
    x = hi - lo;
  }
  const double t = x * x;
  const double c = x - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
  if (k == 0) return 1.0 - ((x * c) / (c - 2.0) - x);
  const double y = 1.0 - ((lo - (x * c) / (2.0 - c)) - hi);
  // y * 2^k, k in [-1075, 1024]: 2^k built from its bits, 2^1024 as 2 * 2^1023, below 2^-1021 in two
  // steps (a subnormal result rounds once, in the last multiplication)
  if (k == 1024) return y * 2.0 * 0x1p1023;
  if (k >= -1021) return y * std::bit_cast<double>(static_cast<std::uint64_t>(1023 + k) << 52);
  return y * std::bit_cast<double>(static_cast<std::uint64_t>(1023 + k + 1000) << 52) * 0x1p-1000;
}

double log(double x) {
  constexpr double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  constexpr double Lg1 = 6.666666666666735130e-01, Lg2 = 3.999999999940941908e-01,
                   Lg3 = 2.857142874366239149e-01, Lg4 = 2.222219843214978396e-01,
                   Lg5 = 1.818357216161805012e-01, Lg6 = 1.531383769920937332e-01,
                   Lg7 = 1.479819860511658591e-01;
  if (x != x) return x;
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (x < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (x == std::numeric_limits<double>::infinity()) return x;
  int k = 0;
  if (x < 0x1p-1022) {  // subnormal: scale up by 2^54
    k -= 54;
    x *= 0x1p54;
  }
  // x = 2^k (1 + f), sqrt(2)/2 < 1 + f < sqrt(2), on the high word's bits as fdlibm does
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  std::int32_t hx = static_cast<std::int32_t>(bits >> 32);
  k += (hx >> 20) - 1023;
  hx &= 0x000fffff;
  const std::int32_t i = (hx + 0x95f64) & 0x100000;
  const std::uint64_t high = static_cast<std::uint64_t>(static_cast<std::uint32_t>(hx | (i ^ 0x3ff00000)));
  x = std::bit_cast<double>((high << 32) | (bits & 0xffffffffull));  // x or x / 2
  k += i >> 20;
  const double f = x - 1.0;
  const double dk = k;
  if ((0x000fffff & (2 + hx)) < 3) {  // -2^-20 <= f < 2^-20
    if (f == 0.0) return k == 0 ? 0.0 : dk * ln2_hi + dk * ln2_lo;
    const double R = f * f * (0.5 - 0.33333333333333333 * f);
    return k == 0 ? f - R : dk * ln2_hi - ((R - dk * ln2_lo) - f);
  }
  const double s = f / (2.0 + f);
  const double z = s * s;
  const double w = z * z;
  const double t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
  const double t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  const double R = t2 + t1;
  if (((hx - 0x6147a) | (0x6b851 - hx)) > 0) {
    const double hfsq = 0.5 * f * f;
    return k == 0 ? f - (hfsq - s * (hfsq + R)) : dk * ln2_hi - ((hfsq - (s * (hfsq + R) + dk * ln2_lo)) - f);
  }
  return k == 0 ? f - s * (f - R) : dk * ln2_hi - ((s * (f - R) - dk * ln2_lo) - f);
}

}  // namespace declash::engine::portable
