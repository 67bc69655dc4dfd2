#include "engine/segment_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <string>

#include "tests/reference/dense_segment_distance.hpp"

namespace declash::engine {
namespace {

using fixtures::dense_segment_distance;

// the wider type each precision is checked against
template <class T> struct Wider;
template <> struct Wider<float> { using type = double; };
template <> struct Wider<double> { using type = long double; };

template <class T> using V3 = Eigen::Matrix<T, 3, 1>;

template <class T>
struct Segments {
  V3<T> p1, q1, p2, q2;
};

// largest coordinate magnitude of the pair (at least 1e-30 so tolerances never vanish)
template <class T>
T scale_of(const Segments<T>& g) {
  const T m = std::max({g.p1.cwiseAbs().maxCoeff(), g.q1.cwiseAbs().maxCoeff(), g.p2.cwiseAbs().maxCoeff(),
                        g.q2.cwiseAbs().maxCoeff()});
  return std::max(m, T(1e-30));
}

template <class T>
::testing::Message describe(const Segments<T>& g) {
  ::testing::Message m;
  m << std::setprecision(std::numeric_limits<T>::max_digits10);
  auto v = [&m](const char* name, const V3<T>& x) {
    m << name << "=(" << x.x() << ", " << x.y() << ", " << x.z() << ") ";
  };
  v("p1", g.p1);
  v("q1", g.q1);
  v("p2", g.p2);
  v("q2", g.q2);
  return m;
}

// Checks one pair against the dense reference, in the wider type, with tolerance k * eps * scale:
// s, t in [0,1]; the returned distance is the distance between the returned points; it is the minimum.
template <class T>
void expect_matches_dense(const Segments<T>& g, double k = 32.0) {
  using R = typename Wider<T>::type;
  SCOPED_TRACE(describe(g));
  const SegmentClosest<T> got = closest_segment_segment<T>(g.p1, g.q1, g.p2, g.q2);
  const V3<R> p1 = g.p1.template cast<R>(), q1 = g.q1.template cast<R>();
  const V3<R> p2 = g.p2.template cast<R>(), q2 = g.q2.template cast<R>();
  const auto want = dense_segment_distance<R>(p1, q1, p2, q2);

  ASSERT_GE(got.s, T(0));
  ASSERT_LE(got.s, T(1));
  ASSERT_GE(got.t, T(0));
  ASSERT_LE(got.t, T(1));
  const R tol = R(k) * R(std::numeric_limits<T>::epsilon()) * R(scale_of(g));
  // the points at the returned s, t, evaluated exactly enough
  const V3<R> c1 = p1 + R(got.s) * (q1 - p1);
  const V3<R> c2 = p2 + R(got.t) * (q2 - p2);
  const R achieved = (c1 - c2).norm();
  EXPECT_NEAR(double(R(got.distance)), double(achieved), double(tol)) << "distance is not achieved by (s, t)";
  // (s, t) is a closest pair: no better than the true minimum, and within tolerance of it
  EXPECT_NEAR(double(achieved), double(want.distance), double(tol)) << "dense minimum " << double(want.distance);
  EXPECT_NEAR(double(R(got.distance)), double(want.distance), double(tol));
}

template <class T>
Segments<T> random_segments(std::mt19937& rng) {
  // coordinates in a 2 m box, occasionally a short or parallel-ish segment to cover the corners
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 9);
  auto point = [&] { return V3<double>(coord(rng), coord(rng), coord(rng)); };
  V3<double> p1 = point(), q1 = point(), p2 = point(), q2 = point();
  switch (kind(rng)) {
    case 0: q1 = p1 + 1e-3 * (q1 - p1); break;          // very short first segment
    case 1: q2 = p2 + (q1 - p1) * coord(rng); break;     // exactly parallel (up to rounding)
    case 2: p2 = p1 + 0.01 * (p2 - p1); break;           // starts very close to the first
    default: break;
  }
  return {p1.cast<T>(), q1.cast<T>(), p2.cast<T>(), q2.cast<T>()};
}

template <class T>
void run_random_pairs(unsigned seed, int count) {
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  int interior = 0;  // pairs whose closest points are inside both segments
  for (int i = 0; i < count; ++i) {
    const Segments<T> g = random_segments<T>(rng);
    expect_matches_dense<T>(g);
    const SegmentClosest<T> got = closest_segment_segment<T>(g.p1, g.q1, g.p2, g.q2);
    if (got.s > T(0) && got.s < T(1) && got.t > T(0) && got.t < T(1)) ++interior;
    if (::testing::Test::HasFailure()) return;
  }
  // representative: both the clamped and the interior regimes occur often
  EXPECT_GT(interior, count / 20);
  EXPECT_LT(interior, count - count / 20);
}

TEST(SegmentDistance, MatchesDenseSamplingOnRandomPairsFloat) { run_random_pairs<float>(12345u, 10000); }

TEST(SegmentDistance, MatchesDenseSamplingOnRandomPairsDouble) { run_random_pairs<double>(67890u, 10000); }

template <class T>
Segments<T> make(double a, double b, double c, double d, double e, double f, double g, double h, double i,
                 double j, double k, double l) {
  return {V3<double>(a, b, c).cast<T>(), V3<double>(d, e, f).cast<T>(), V3<double>(g, h, i).cast<T>(),
          V3<double>(j, k, l).cast<T>()};
}

template <class T>
void hand_made_cases() {
  // parallel, overlapping: distance is the gap between the lines
  expect_matches_dense<T>(make<T>(0, 0, 0, 2, 0, 0, 1, 0.5, 0, 3, 0.5, 0));
  // parallel, overlapping, opposite directions
  expect_matches_dense<T>(make<T>(0, 0, 0, 2, 0, 0, 3, 0.5, 0, 1, 0.5, 0));
  // parallel, disjoint: end to end gap
  expect_matches_dense<T>(make<T>(0, 0, 0, 1, 0, 0, 2, 1, 0, 3, 1, 0));
  expect_matches_dense<T>(make<T>(0, 0, 0, 1, 0, 0, 3, 1, 0, 2, 1, 0));
  // collinear, disjoint and overlapping
  expect_matches_dense<T>(make<T>(0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0));
  expect_matches_dense<T>(make<T>(0, 0, 0, 2, 0, 0, 1, 0, 0, 3, 0, 0));
  expect_matches_dense<T>(make<T>(0, 0, 0, 1, 0, 0, 3, 0, 0, 2, 0, 0));
  // touching end to end and end to middle
  expect_matches_dense<T>(make<T>(0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 1, 0));
  expect_matches_dense<T>(make<T>(-1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 1));
  // crossing (distance 0) and skew crossing at a known height
  expect_matches_dense<T>(make<T>(-1, 0, 0, 1, 0, 0, 0, -1, 0, 0, 1, 0));
  expect_matches_dense<T>(make<T>(-1, 0, 0, 1, 0, 0, 0, -1, 0.25, 0, 1, 0.25));
  // T-shaped: the stem ends short of the bar
  expect_matches_dense<T>(make<T>(-1, 0, 0, 1, 0, 0, 0.3, 0.2, 0, 0.3, 2, 0));
  // zero-length first, second and both
  expect_matches_dense<T>(make<T>(0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0, 0, 0, 1, 0, 0));
  expect_matches_dense<T>(make<T>(0, 0, 0, 1, 0, 0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5));
  expect_matches_dense<T>(make<T>(1, 2, 3, 1, 2, 3, -1, 0, 2, -1, 0, 2));
  expect_matches_dense<T>(make<T>(1, 2, 3, 1, 2, 3, 1, 2, 3, 1, 2, 3));
}

TEST(SegmentDistance, HandMadeDegenerateCasesMatchDenseSamplingFloat) { hand_made_cases<float>(); }
TEST(SegmentDistance, HandMadeDegenerateCasesMatchDenseSamplingDouble) { hand_made_cases<double>(); }

TEST(SegmentDistance, HandComputedDistancesAreExact) {
  // skew crossing at height 0.25, closest points in the middle of both
  {
    const auto g = make<double>(-1, 0, 0, 1, 0, 0, 0, -1, 0.25, 0, 1, 0.25);
    const auto r = closest_segment_segment<double>(g.p1, g.q1, g.p2, g.q2);
    EXPECT_DOUBLE_EQ(r.distance, 0.25);
    EXPECT_DOUBLE_EQ(r.s, 0.5);
    EXPECT_DOUBLE_EQ(r.t, 0.5);
  }
  // parallel, disjoint: gap from (1,0,0) to (2,1,0) is sqrt(2), at s = 1, t = 0
  {
    const auto g = make<double>(0, 0, 0, 1, 0, 0, 2, 1, 0, 3, 1, 0);
    const auto r = closest_segment_segment<double>(g.p1, g.q1, g.p2, g.q2);
    EXPECT_DOUBLE_EQ(r.distance, std::sqrt(2.0));
    EXPECT_DOUBLE_EQ(r.s, 1.0);
    EXPECT_DOUBLE_EQ(r.t, 0.0);
  }
  // T-shape: stem end (0.3, 0.2, 0) is 0.2 from the bar at s = 0.65
  {
    const auto g = make<double>(-1, 0, 0, 1, 0, 0, 0.3, 0.2, 0, 0.3, 2, 0);
    const auto r = closest_segment_segment<double>(g.p1, g.q1, g.p2, g.q2);
    EXPECT_NEAR(r.distance, 0.2, 1e-15);
    EXPECT_NEAR(r.s, 0.65, 1e-15);
    EXPECT_EQ(r.t, 0.0);
  }
}

// Two meter-long bones through nearly the same region, `angle` radians apart, in float32, against the
// double dense reference on the same float inputs. The cross-product form of D keeps the error at
// rounding level; a c - b^2 would lose it all below about 3e-4 rad.
TEST(SegmentDistance, NearParallelMeterScaleBonesInFloatMatchDoubleReference) {
  const unsigned seed = 2024u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double angle : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7}) {
    SCOPED_TRACE(::testing::Message() << "angle " << angle);
    for (int i = 0; i < 200; ++i) {
      // a random frame: bone 1 along e1, bone 2 tilted by angle towards e2, offset by a small gap
      const V3<double> e1 = V3<double>(unit(rng), unit(rng), unit(rng)).normalized();
      const V3<double> e2 = e1.unitOrthogonal();
      const V3<double> e3 = e1.cross(e2);
      const V3<double> origin(unit(rng), 1.0 + unit(rng), unit(rng));  // around standing height
      const double gap = 0.02 * (1.0 + unit(rng));
      const double shift = 0.6 * unit(rng);  // overlapping or sticking out past the end
      const V3<double> dir2 = std::cos(angle) * e1 + std::sin(angle) * e2;
      // even i: the lines cross (gap apart) in the middle of bone 2, so the closest points are interior
      // and a wrong s costs distance; odd i: bone 2 starts at the crossing, so they clamp to its end
      const V3<double> centring = i % 2 ? V3<double>::Zero() : V3<double>(0.5 * (e1 - dir2));
      const V3<double> start = origin + gap * e3 + shift * e1 + centring;
      Segments<float> g;
      g.p1 = origin.cast<float>();
      g.q1 = (origin + e1).cast<float>();
      g.p2 = start.cast<float>();
      g.q2 = (start + dir2).cast<float>();
      expect_matches_dense<float>(g);
      if (::testing::Test::HasFailure()) return;
    }
  }
}

}  // namespace
}  // namespace declash::engine
