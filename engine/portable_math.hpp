#pragma once
// sin, cos, atan2, exp and log in double built only from IEEE-exact operations (+ - * / and comparisons), so a
// result is the same bits on every CPU, ISA and libm. glibc picks its own sin/cos/atan2 per CPU (FMA
// variants), which can differ in the last bit; one such bit rounded into a float quaternion changes an
// output file. Every result path of the engine, and the synthetic generator (datasets/), use these
// instead of <cmath>'s transcendentals.
//
// The algorithms are FreeBSD msun's (fdlibm): Cody-Waite reduction by pi/2 in three parts, then the
// minimax polynomials of __kernel_sin / __kernel_cos on [-pi/4, pi/4], and atan's table of four
// breakpoints with an 11-term polynomial. fdlibm documents each as faithful (error < 1 ulp), which
// tests/engine/portable_math_test.cpp checks against libm on dense sweeps.
// Requires round-to-nearest and no FMA contraction (the build sets -ffp-contract=off).

namespace declash::engine::portable {

// sin and cos of x (radians). Faithful for |x| < 2^20 * pi / 2 (about 1.6e6); beyond, still the same
// bits everywhere but less accurate (the engine's angles are at most a few pi). NaN and inf give NaN.
void sin_cos(double x, double& sin_x, double& cos_x);
double sin(double x);
double cos(double x);

// atan(x) in [-pi/2, pi/2], faithful.
double atan(double x);

// The angle of (x, y) in [-pi, pi], faithful, with C's signed-zero and infinity rules.
double atan2(double y, double x);

// e^x, faithful where the result is a normal double (about -708 < x < 709.78); 0 below -745.13, inf
// above 709.78, NaN for NaN.
// fdlibm's e_exp.c. (The synthetic generator draws log-uniform depths with it.)
double exp(double x);

// ln x for x > 0 (subnormals included), faithful; -inf at 0, NaN below 0 or for NaN, inf at inf.
// fdlibm's e_log.c.
double log(double x);

}  // namespace declash::engine::portable
