#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <random>

#include "tests/engine/batch_fixtures.hpp"

namespace declash::engine {
namespace {

using fixtures::KernelHarness;
using fixtures::Quat;
using fixtures::Vec3;

// Box gap of two point sets grown by their radii, in double: > 0 when the boxes are apart
double box_gap(const std::vector<Vec3<double>>& a, double ra, const std::vector<Vec3<double>>& b, double rb) {
  Vec3<double> alo = a[0], ahi = a[0], blo = b[0], bhi = b[0];
  for (const auto& p : a) alo = alo.cwiseMin(p), ahi = ahi.cwiseMax(p);
  for (const auto& p : b) blo = blo.cwiseMin(p), bhi = bhi.cwiseMax(p);
  alo.array() -= ra, ahi.array() += ra, blo.array() -= rb, bhi.array() += rb;
  return std::max((alo - bhi).maxCoeff(), (blo - ahi).maxCoeff());
}

// Every sphere and capsule pair-frame that penetrates (double reference, all pairs tested) lies in a
// live chunk, and a chunk is live exactly when the pair's boxes over the chunk overlap (brute force in
// double, away from ties at float rounding). Frames come in runs of similar poses, as
// consecutive frames of a motion do, so that the boxes cull.
void expect_candidates_cover_all_pairs(const Skeleton& skel, unsigned seed) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const Params params;
  const int frames = 96;
  // runs of kChunkLanes frames around one base pose, every joint turned by up to ~0.03 rad
  const auto bases = fixtures::mixed_frames(skel, params, rng, frames / kChunkLanes);
  std::normal_distribution<float> jitter(0.0f, 0.015f);
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) {
    poses.push_back(bases[static_cast<std::size_t>(f / kChunkLanes)]);
    for (auto& q : poses.back()) {
      const Quat<float> turn(1.0f, jitter(rng), jitter(rng), jitter(rng));
      q = (q * turn).normalized();
    }
    // the kernels work root-relative (root rotation dropped); boxes, unlike energies, depend on it
    poses.back()[0] = Quat<float>::Identity();
  }
  KernelHarness h(skel, params, frames);
  h.gather(fixtures::to_wxyz(poses), frames);
  h.fk();
  h.kernels.cull_pairs(h.model, h.state(), h.state().valid, true);
  const std::size_t chunks = h.lanes() / kChunkLanes;
  const std::size_t spheres = skel.sphere_pairs.size();

  std::vector<std::vector<Vec3<double>>> x(static_cast<std::size_t>(frames));
  std::int64_t penetrating = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    std::vector<Quat<double>> q = fixtures::cast_pose<double>(poses[f]);
    x[f].resize(q.size());
    std::vector<Quat<double>> rot(q.size());
    scalar::forward_kinematics<double>(skel, q.data(), Vec3<double>::Zero(), x[f].data(), rot.data());
    std::vector<std::uint8_t> pen;
    scalar::energy<double>(skel, params, x[f].data(), &pen);
    for (std::size_t k = 0; k < pen.size(); ++k) {
      if (!pen[k]) continue;
      ++penetrating;
      const std::size_t ch = f / kChunkLanes;
      const std::uint8_t live = k < spheres ? h.state().sphere_live[k * chunks + ch]
                                            : h.state().capsule_live[(k - spheres) * chunks + ch];
      EXPECT_EQ(live, 1u) << "frame " << f << " " << pair_name(skel, static_cast<int>(k));
    }
  }
  constexpr double kSlack = 1e-5;
  // Ties: a box face of float positions is off by at most half of fk_distance_rounding (it bounds a
  // distance, twice a position's error), so a gap, the difference of two faces, by at most delta; the
  // kernel's float face x - (r + slack) adds two roundings of u (|x| + r + slack) each, below delta too
  // (delta counts 16 u per level of the body's reach). A gap within 2 delta of zero may go either way.
  const double tie = 2.0 * fixtures::fk_distance_rounding(skel);
  for (std::size_t ch = 0; ch < chunks; ++ch) {
    const std::size_t first = ch * kChunkLanes, last = std::min<std::size_t>(first + kChunkLanes, frames);
    auto points = [&](std::initializer_list<int> joints) {
      std::vector<Vec3<double>> out;
      for (std::size_t f = first; f < last; ++f)
        for (int j : joints) out.push_back(x[f][static_cast<std::size_t>(j)]);
      return out;
    };
    for (std::size_t k = 0; k < spheres; ++k) {
      const int i = skel.sphere_pairs[k].i, j = skel.sphere_pairs[k].j;
      const double gap = box_gap(points({i}), double(skel.joint_radius[static_cast<std::size_t>(i)]) + kSlack, points({j}),
                                 double(skel.joint_radius[static_cast<std::size_t>(j)]) + kSlack);
      const std::uint8_t live = h.state().sphere_live[k * chunks + ch];
      if (std::abs(gap) > tie) {
        EXPECT_EQ(live, gap < 0 ? 1u : 0u) << "chunk " << ch << " sphere pair " << k;
      }
    }
    for (std::size_t k = 0; k < skel.capsule_pairs.size(); ++k) {
      const int m = skel.capsule_pairs[k].m, n = skel.capsule_pairs[k].n;
      const double gap = box_gap(points({skel.joint_parent[m], m}), double(skel.capsule_radius(m)) + kSlack,
                                 points({skel.joint_parent[n], n}), double(skel.capsule_radius(n)) + kSlack);
      const std::uint8_t live = h.state().capsule_live[k * chunks + ch];
      if (std::abs(gap) > tie) {
        EXPECT_EQ(live, gap < 0 ? 1u : 0u) << "chunk " << ch << " capsule pair " << k;
      }
    }
  }
  // the counters are per frame: a pair-frame is tested when the pair's boxes over that frame overlap.
  // Boxes of float positions are off by at most the float FK's rounding (fixtures::fk_distance_rounding
  // bounds a distance, so it bounds a box face too): boxes that overlap even shrunk by it are tested,
  // boxes that overlap only grown by it are ties
  const double delta = fixtures::fk_distance_rounding(skel);
  std::int64_t sure_overlaps = 0, maybe_overlaps = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    for (const BonePair pair : skel.capsule_pairs) {
      const int m = pair.m, n = pair.n;
      const auto bone = [&](int b) { return std::vector<Vec3<double>>{x[f][static_cast<std::size_t>(skel.joint_parent[b])], x[f][static_cast<std::size_t>(b)]}; };
      const double gap = box_gap(bone(m), double(skel.capsule_radius(m)) + kSlack, bone(n),
                                 double(skel.capsule_radius(n)) + kSlack);
      sure_overlaps += gap < -delta ? 1 : 0;
      maybe_overlaps += gap < delta ? 1 : 0;
    }
  }
  EXPECT_GT(penetrating, 10);
  // it culls: far fewer pair-frames reach the exact test than exist
  EXPECT_GT(h.state().pairs_culled, h.state().pairs_tested);
  EXPECT_EQ(h.state().pairs_tested + h.state().pairs_culled,
            static_cast<std::int64_t>(frames) * static_cast<std::int64_t>(skel.capsule_pairs.size()));
  EXPECT_GE(h.state().pairs_tested, sure_overlaps);
  EXPECT_LE(h.state().pairs_tested, maybe_overlaps);
}

TEST(BroadphaseBatch, BroadphaseFindsSameCandidatesAsAllPairs) {
  expect_candidates_cover_all_pairs(fixtures::smpl24(), 801);
  expect_candidates_cover_all_pairs(fixtures::robot(), 802);
}

TEST(BroadphaseBatch, OwnCapsuleRadiiFindSameCandidatesAsAllPairs) {
  expect_candidates_cover_all_pairs(fixtures::smpl24_own_capsules(803), 803);
}

TEST(BroadphaseBatch, ChunksWithoutSurvivorsAreSkippedAndPaddingIsNotCounted) {
  // every frame is the rest pose of the robot: a chunk's liveness is the rest pose's, per pair
  const Skeleton skel = fixtures::robot();
  std::vector<std::vector<Quat<float>>> poses(5, std::vector<Quat<float>>(static_cast<std::size_t>(skel.num_joints),
                                                                          Quat<float>::Identity()));
  KernelHarness h(skel, Params{}, 40);
  h.gather(fixtures::to_wxyz(poses), 5);
  h.fk();
  h.kernels.cull_pairs(h.model, h.state(), h.state().valid, true);
  const std::size_t chunks = h.lanes() / kChunkLanes;
  ASSERT_EQ(chunks, 3u);
  std::int64_t live_pairs = 0;
  for (std::size_t k = 0; k < skel.capsule_pairs.size(); ++k) {
    // chunks 1 and 2 hold only padding: never live
    EXPECT_EQ(h.state().capsule_live[k * chunks + 1], 0);
    EXPECT_EQ(h.state().capsule_live[k * chunks + 2], 0);
    live_pairs += h.state().capsule_live[k * chunks];
  }
  EXPECT_EQ(h.state().pairs_tested, 5 * live_pairs);
  EXPECT_EQ(h.state().pairs_tested + h.state().pairs_culled, 5 * static_cast<std::int64_t>(skel.capsule_pairs.size()));
}

}  // namespace
}  // namespace declash::engine
