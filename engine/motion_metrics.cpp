#include "engine/motion_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/assert.hpp"
#include "engine/scalar_reference.hpp"
#include "engine/temporal_falloff.hpp"

namespace declash::engine {
namespace {

using Vec3d = scalar::Vec3<double>;
using Quatd = scalar::Quat<double>;

// world joint positions of frame f, in double (the jitter metric sums small differences)
void world_positions(const Skeleton& skel, std::span<const float> rotations, std::span<const float> root, std::int64_t f,
                     std::vector<Quatd>& local, std::vector<Quatd>& world, std::vector<Vec3d>& out) {
  const auto joints = static_cast<std::size_t>(skel.num_joints);
  const std::size_t base = static_cast<std::size_t>(f) * joints * 4;
  for (std::size_t j = 0; j < joints; ++j)
    local[j] = Quatd(rotations[base + 4 * j], rotations[base + 4 * j + 1], rotations[base + 4 * j + 2],
                     rotations[base + 4 * j + 3]);
  const std::size_t r = static_cast<std::size_t>(f) * 3;
  scalar::forward_kinematics<double>(skel, local.data(), Vec3d(root[r], root[r + 1], root[r + 2]), out.data(),
                                     world.data());
}

// sums of squared second differences of one clip: of the before positions, the after positions and
// their difference; returns the number of terms (interior frames times joints)
std::int64_t clip_jitter(const ClipRange& clip, std::span<const float> original, std::span<const float> repaired,
                         std::span<const float> root, double& before, double& after, double& change) {
  const Skeleton& skel = *clip.skeleton;
  const auto joints = static_cast<std::size_t>(skel.num_joints);
  if (clip.length < 3) return 0;
  std::vector<Quatd> local(joints), world(joints);
  // a ring of three frames of positions, before and after
  std::vector<Vec3d> xb[3], xa[3];
  for (int k = 0; k < 3; ++k) {
    xb[k].resize(joints);
    xa[k].resize(joints);
  }
  std::int64_t terms = 0;
  for (std::int64_t f = clip.start; f < clip.start + clip.length; ++f) {
    const auto slot = static_cast<std::size_t>((f - clip.start) % 3);
    world_positions(skel, original, root, f, local, world, xb[slot]);
    world_positions(skel, repaired, root, f, local, world, xa[slot]);
    if (f - clip.start < 2) continue;
    const std::size_t prev = (slot + 2) % 3, prev2 = (slot + 1) % 3;
    for (std::size_t j = 0; j < joints; ++j) {
      const Vec3d db = xb[slot][j] - 2.0 * xb[prev][j] + xb[prev2][j];
      const Vec3d da = xa[slot][j] - 2.0 * xa[prev][j] + xa[prev2][j];
      before += db.squaredNorm();
      after += da.squaredNorm();
      change += (da - db).squaredNorm();
      ++terms;
    }
  }
  return terms;
}

}  // namespace

double median_of(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

MotionMetrics compare_motion(std::span<const ClipRange> clips, int joints, std::span<const float> original,
                             std::span<const float> repaired, std::span<const float> root_translation,
                             std::span<const EnergyParts> before, std::span<const EnergyParts> after) {
  const std::size_t n = before.size();
  const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
  DECLASH_ASSERT(after.size() == n && original.size() == n * per_frame && repaired.size() == n * per_frame);
  DECLASH_ASSERT(root_translation.size() == n * 3);

  MotionMetrics m;
  m.frames = static_cast<std::int64_t>(n);
  std::vector<double> changes;
  for (std::size_t f = 0; f < n; ++f) {
    const float* a = original.data() + f * per_frame;
    const float* b = repaired.data() + f * per_frame;
    const bool changed = std::memcmp(a, b, per_frame * sizeof(float)) != 0;
    m.frames_changed += changed ? 1 : 0;
    const double change = changed ? double(largest_rotation_change(a, b, joints)) : 0.0;
    if (after[f].total > 0.0f) ++m.colliding_after;
    if (before[f].total > 0.0f) {
      ++m.colliding_before;
      if (after[f].penetration <= 1e-4f) ++m.within_0p1mm;
      if (after[f].penetration <= 1e-3f) ++m.within_1mm;
      if (after[f].total == 0.0f) ++m.zero_energy;
      changes.push_back(change);
      m.max_rotation_change = std::max(m.max_rotation_change, change);
    } else {
      m.max_clean_rotation_change = std::max(m.max_clean_rotation_change, change);
    }
  }
  m.median_rotation_change = median_of(changes);

  // jitter, clip by clip (second differences never straddle two clips)
  double sum_before = 0.0, sum_after = 0.0, sum_change = 0.0;
  std::int64_t terms = 0;
  for (const ClipRange& clip : clips) {
    DECLASH_ASSERT(clip.skeleton && clip.skeleton->num_joints == joints);
    DECLASH_ASSERT(clip.start >= 0 && clip.start + clip.length <= static_cast<std::int64_t>(n));
    terms += clip_jitter(clip, original, repaired, root_translation, sum_before, sum_after, sum_change);
  }
  if (terms > 0) {
    m.jitter_before = sum_before / double(terms);
    m.jitter_after = sum_after / double(terms);
    if (m.jitter_before > 0.0) {
      m.jitter_added = m.jitter_after / m.jitter_before - 1.0;
      m.correction_jitter = sum_change / double(terms) / m.jitter_before;
    }
  }
  return m;
}

}  // namespace declash::engine
