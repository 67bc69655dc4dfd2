#pragma once
// Brute-force twin of engine/segment_distance.hpp, sharing none of Ericson's algebra.
//
// For a fixed s, the closest point of segment 2 to P(s) = p1 + s u is an exact clamped projection, so
// h(s) = min_t |P(s) - (p2 + t v)|^2 is computed exactly. h is convex in s (the squared distance from a
// point moving on a line to a convex set), so a dense grid over s followed by golden-section refinement
// around the best sample finds its minimum to working precision, whatever the configuration (parallel,
// degenerate, crossing). Run it in a wider type than the code under test (double for float, long double
// for double).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace declash::fixtures {

template <class R>
struct DenseClosest {
  R s;         // parameter on segment 1, in [0,1]
  R t;         // parameter on segment 2, in [0,1]
  R distance;  // minimum distance between the segments
};

// Exact closest parameter in [0,1] on the segment p + t v to the point x (t = 0 when v = 0).
template <class R>
R project_onto_segment(const Eigen::Matrix<R, 3, 1>& x, const Eigen::Matrix<R, 3, 1>& p,
                       const Eigen::Matrix<R, 3, 1>& v) {
  const R c = v.dot(v);
  if (c == R(0)) return R(0);
  return std::clamp((x - p).dot(v) / c, R(0), R(1));
}

// Minimum distance between segments [p1, q1] and [p2, q2]; `samples` grid points over s, then
// golden-section search inside the bracket of the best sample.
template <class R>
DenseClosest<R> dense_segment_distance(const Eigen::Matrix<R, 3, 1>& p1, const Eigen::Matrix<R, 3, 1>& q1,
                                       const Eigen::Matrix<R, 3, 1>& p2, const Eigen::Matrix<R, 3, 1>& q2,
                                       int samples = 512) {
  using V = Eigen::Matrix<R, 3, 1>;
  const V u = q1 - p1;
  const V v = q2 - p2;
  auto squared = [&](R s) {
    const V x = p1 + s * u;
    const R t = project_onto_segment<R>(x, p2, v);
    return (x - (p2 + t * v)).squaredNorm();
  };

  // coarse grid, endpoints included
  int best = 0;
  R best_value = squared(R(0));
  for (int i = 1; i <= samples; ++i) {
    const R value = squared(R(i) / R(samples));
    if (value < best_value) {
      best_value = value;
      best = i;
    }
  }

  // golden-section search on the convex h inside [best - 1, best + 1] / samples
  R lo = R(std::max(best - 1, 0)) / R(samples);
  R hi = R(std::min(best + 1, samples)) / R(samples);
  const R ratio = (std::sqrt(R(5)) - R(1)) / R(2);
  R x1 = hi - ratio * (hi - lo);
  R x2 = lo + ratio * (hi - lo);
  R f1 = squared(x1);
  R f2 = squared(x2);
  for (int iter = 0; iter < 200 && hi - lo > R(0); ++iter) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - ratio * (hi - lo);
      f1 = squared(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + ratio * (hi - lo);
      f2 = squared(x2);
    }
  }

  // keep the best of everything evaluated (the grid sample, the bracket ends, the last probes)
  R s = R(best) / R(samples);
  for (R candidate : {lo, hi, x1, x2}) {
    const R value = squared(candidate);
    if (value < best_value) {
      best_value = value;
      s = candidate;
    }
  }
  const R t = project_onto_segment<R>(V(p1 + s * u), p2, v);
  return {s, t, std::sqrt(best_value)};
}

}  // namespace declash::fixtures
