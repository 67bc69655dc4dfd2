// The fast paths of detection against brute-force twins: gather's vectorised validity test and
// 4x4 transposes, and scatter's inverse transposes (engine/fk_batch.cpp).

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "tests/engine/batch_fixtures.hpp"

namespace declash::engine {
namespace {

using fixtures::KernelHarness;
using fixtures::Quat;

// the avx2 variant exists on x86-64 targets only (engine/CMakeLists.txt)
const BatchKernels* const kIsas[] = {
    &batch_kernels_baseline(),
#if DECLASH_KERNEL_AVX2
    &batch_kernels_avx2(),
#endif
};

// DESIGN §3's rule for one quaternion, written out directly in float: the expected verdict and value
bool reference_accept(const Params& params, float q[4], bool& renormalized) {
  for (int c = 0; c < 4; ++c)
    if (!std::isfinite(q[c])) return false;
  const float norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  const float norm = std::sqrt(norm2);
  const float tol = params.quat_norm_tolerance;
  if (norm >= 1.0f - tol && norm <= 1.0f + tol) return true;
  if (!params.renormalize || !(norm2 > 0.0f) || !std::isfinite(norm2)) return false;
  for (int c = 0; c < 4; ++c) q[c] /= norm;
  renormalized = true;
  return true;
}

// frames with quaternions on both sides of the tolerance band's edges, non-finite, zero and huge ones
std::vector<float> awkward_frames(int joints, int frames, float tol, std::mt19937& rng) {
  std::vector<float> flat;
  std::uniform_int_distribution<int> kind(0, 11);
  for (int f = 0; f < frames; ++f) {
    const auto pose = fixtures::random_pose<float>(joints, rng);
    const std::vector<float> one = fixtures::to_wxyz({pose});
    flat.insert(flat.end(), one.begin(), one.end());
  }
  std::uniform_int_distribution<int> joint(0, joints - 1);
  for (int f = 0; f < frames; ++f) {
    const int k = kind(rng);
    if (k >= 8) continue;  // a third of the frames stay as drawn
    float* q = flat.data() + (static_cast<std::size_t>(f) * static_cast<std::size_t>(joints) +
                              static_cast<std::size_t>(joint(rng))) * 4;
    const float edge = k % 2 ? 1.0f + tol : 1.0f - tol;
    switch (k) {
      case 0: q[1] = std::numeric_limits<float>::quiet_NaN(); break;
      case 1: q[2] = -std::numeric_limits<float>::infinity(); break;
      case 2: for (int c = 0; c < 4; ++c) q[c] = 0.0f; break;
      case 3: for (int c = 0; c < 4; ++c) q[c] = 3e19f; break;  // finite, |q|^2 overflows
      default: {
        // scaled to land within a few ulps of a band edge, inside or outside
        const float scale = std::nextafter(edge, k < 6 ? 0.0f : 2.0f);
        for (int c = 0; c < 4; ++c) q[c] *= scale;
      }
    }
  }
  return flat;
}

void expect_gather_matches_rule(const BatchKernels& isa, bool renormalize, bool indexed, unsigned seed) {
  SCOPED_TRACE(std::string(isa.isa) + (renormalize ? " renormalize" : "") + (indexed ? " indexed" : "") +
               " seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const Skeleton skel = fixtures::smpl24();
  Params params;
  params.renormalize = renormalize;
  const int frames = 83;  // not a multiple of 4 or of the chunk
  const std::vector<float> flat = awkward_frames(skel.num_joints, frames, params.quat_norm_tolerance, rng);
  std::vector<std::int64_t> index(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) index[static_cast<std::size_t>(f)] = (f * 37 + 5) % frames;  // a permutation
  KernelHarness h(skel, params, frames, isa);
  h.kernels.gather(h.model, h.state(), flat.data(), indexed ? index.data() : nullptr, frames);

  const std::size_t frame_floats = static_cast<std::size_t>(skel.num_joints) * 4;
  int invalid = 0, renormalized = 0;
  for (std::size_t f = 0; f < h.lanes(); ++f) {
    std::vector<float> expect(frame_floats);
    bool ok = false, renorm = false;
    if (f < static_cast<std::size_t>(frames)) {
      const std::size_t source = indexed ? static_cast<std::size_t>(index[f]) : f;
      ok = true;
      for (std::size_t j = 0; j < static_cast<std::size_t>(skel.num_joints); ++j) {
        float q[4];
        for (std::size_t c = 0; c < 4; ++c) q[c] = flat[source * frame_floats + 4 * j + c];
        ok = reference_accept(params, q, renorm) && ok;
        for (std::size_t c = 0; c < 4; ++c) expect[4 * j + c] = q[c];
      }
    }
    if (!ok) {
      renorm = false;
      for (std::size_t j = 0; j < static_cast<std::size_t>(skel.num_joints); ++j)
        for (std::size_t c = 0; c < 4; ++c) expect[4 * j + c] = c == 0 ? 1.0f : 0.0f;
    }
    invalid += ok ? 0 : 1;
    renormalized += renorm ? 1 : 0;
    EXPECT_EQ(h.state().valid[f], ok ? 1 : 0) << "lane " << f;
    EXPECT_EQ(h.state().renormalized[f], renorm ? 1 : 0) << "lane " << f;
    for (int j = 0; j < skel.num_joints; ++j)
      for (int c = 0; c < 4; ++c)
        EXPECT_EQ(std::bit_cast<std::uint32_t>(h.quat(j, c, f)),
                  std::bit_cast<std::uint32_t>(expect[4 * static_cast<std::size_t>(j) + static_cast<std::size_t>(c)]))
            << "lane " << f << " joint " << j << " component " << c;
  }
  // the corpus really exercises both verdicts (and renormalisation when asked for)
  EXPECT_GT(invalid, static_cast<int>(h.lanes()) - frames + 5);
  EXPECT_LT(invalid, static_cast<int>(h.lanes()) - 20);
  if (renormalize) { EXPECT_GT(renormalized, 3); }
}

TEST(DetectionFastPaths, GatherMatchesTheScalarValidityRuleBitForBit) {
  unsigned seed = 500;
  for (const BatchKernels* isa : kIsas)
    for (bool renormalize : {false, true})
      for (bool indexed : {false, true}) expect_gather_matches_rule(*isa, renormalize, indexed, seed++);
}

TEST(DetectionFastPaths, ScatterInvertsGatherOnValidFrames) {
  const Skeleton skel = fixtures::smpl24();
  for (const BatchKernels* isa : kIsas) {
    const unsigned seed = 601;
    SCOPED_TRACE(std::string(isa->isa) + " seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const int frames = 45;
    std::vector<std::vector<Quat<float>>> poses;
    for (int f = 0; f < frames; ++f) poses.push_back(fixtures::random_pose<float>(skel.num_joints, rng));
    const std::vector<float> flat = fixtures::to_wxyz(poses);
    std::vector<std::int64_t> index(static_cast<std::size_t>(frames));
    for (int f = 0; f < frames; ++f) index[static_cast<std::size_t>(f)] = (f * 7 + 3) % frames;
    KernelHarness h(skel, Params{}, frames, *isa);
    h.kernels.gather(h.model, h.state(), flat.data(), index.data(), frames);
    std::vector<float> out(flat.size(), -7.0f);
    h.kernels.scatter(h.model, h.state(), out.data(), index.data(), frames);
    EXPECT_EQ(fixtures::bytes_of(out), fixtures::bytes_of(flat));
  }
}

}  // namespace
}  // namespace declash::engine
