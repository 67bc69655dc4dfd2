#pragma once
// Closest points between two segments (Ericson, Real-Time Collision Detection §5.1.9), scalar.
//
// With u = q1 - p1, v = q2 - p2, w0 = p1 - p2 and a = u.u, b = u.v, c = v.v, d = u.w0, e = v.w0,
// the squared distance f(s,t) = |w0 + s u - t v|^2 is minimised over [0,1]^2 by
//   s = (b e - c d) / D,  D = a c - b^2,  then  t = (b s + e) / c,  then  s = (t b - d) / a,
// each clamped to [0,1]. The seed wrote the last step as (d + t b) / a; df/ds = 0 gives (t b - d) / a.
// D is |u x v|^2 and b e - c d is (u x v).(v x w0) (Lagrange's identity), which avoids the
// cancellation of a c - b^2 on near-parallel bones.
//
// Degenerate cases, handled without branches on the data path:
// - parallel (D <= eps a c, relative): start from s = 0; one t and one s solve then give a closest pair.
// - zero-length u (a = 0): then b = d = 0, so (t b - d) / max(a, tiny) = 0 and s stays 0.
// - zero-length v (c = 0): likewise t = e / max(c, tiny) = 0.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace declash::engine {

template <class T>
struct SegmentClosest {
  T s;         // parameter on segment 1, in [0,1]
  T t;         // parameter on segment 2, in [0,1]
  T distance;  // |(p1 + s u) - (p2 + t v)|
};

// Relative threshold on sin^2 of the angle between the segments below which they count as parallel.
template <class T>
constexpr T parallel_epsilon() {
  return T(64) * std::numeric_limits<T>::epsilon() * std::numeric_limits<T>::epsilon();
}

template <class T>
inline T clamp01(T x) {
  // max first, so that NaN from 0/0 becomes 0 rather than propagating
  return std::min(std::max(x, T(0)), T(1));
}

template <class T>
SegmentClosest<T> closest_segment_segment(const Eigen::Matrix<T, 3, 1>& p1, const Eigen::Matrix<T, 3, 1>& q1,
                                          const Eigen::Matrix<T, 3, 1>& p2, const Eigen::Matrix<T, 3, 1>& q2) {
  using V = Eigen::Matrix<T, 3, 1>;
  const V u = q1 - p1;
  const V v = q2 - p2;
  const V w0 = p1 - p2;
  const T a = u.dot(u);
  const T b = u.dot(v);
  const T c = v.dot(v);
  const T d = u.dot(w0);
  const T e = v.dot(w0);
  const V uxv = u.cross(v);
  const T denom = uxv.dot(uxv);
  const T tiny = std::numeric_limits<T>::min();

  // line-line solution, or s = 0 when (nearly) parallel or degenerate
  T s = T(0);
  if (denom > parallel_epsilon<T>() * a * c) s = clamp01(uxv.dot(v.cross(w0)) / denom);
  // re-solve t from s, then s from t (the erratum's sign), each clamped
  const T t = clamp01((b * s + e) / std::max(c, tiny));
  s = clamp01((t * b - d) / std::max(a, tiny));

  const V diff = w0 + s * u - t * v;
  return {s, t, std::sqrt(diff.dot(diff))};
}

}  // namespace declash::engine
