#include "engine/temporal_falloff.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "engine/assert.hpp"
#include "engine/portable_math.hpp"

namespace declash::engine {
namespace {

struct Quatd {
  double w, x, y, z;
};

Quatd load_unit(const float* q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double norm = std::sqrt(w * w + x * x + y * y + z * z);
  // a zero quaternion never reaches here (invalid frames are fixed), but stay finite anyway
  if (!(norm > 0.0)) return {1.0, 0.0, 0.0, 0.0};
  return {w / norm, x / norm, y / norm, z / norm};
}

// Hamilton product a * b
Quatd multiply(const Quatd& a, const Quatd& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Quatd conjugate(const Quatd& q) { return {q.w, -q.x, -q.y, -q.z}; }

// exp of a rotation vector: (cos(theta / 2), sin(theta / 2) axis)
Quatd exp_rotation(const double v[3]) {
  const double theta = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (theta == 0.0) return {1.0, 0.0, 0.0, 0.0};
  // portable sin/cos: the same bits on every CPU (engine/portable_math.hpp)
  double half_sin, half_cos;
  portable::sin_cos(0.5 * theta, half_sin, half_cos);
  const double s = half_sin / theta;
  return {half_cos, s * v[0], s * v[1], s * v[2]};
}

// log of a unit quaternion as a rotation vector, on the short way round (q and -q alike)
void log_rotation(Quatd q, double out[3]) {
  if (q.w < 0.0) q = {-q.w, -q.x, -q.y, -q.z};
  const double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (s == 0.0) {
    out[0] = out[1] = out[2] = 0.0;
    return;
  }
  // atan2 keeps the angle accurate near 0 and near pi, where acos(w) is not
  const double theta = 2.0 * portable::atan2(s, q.w);
  const double k = theta / s;
  out[0] = k * q.x;
  out[1] = k * q.y;
  out[2] = k * q.z;
}

// nearest source frame within window on one side of f (step -1 or +1), or -1
std::int64_t nearest_source(std::span<const FalloffRole> role, std::int64_t f, int window, int step) {
  const auto n = static_cast<std::int64_t>(role.size());
  for (int d = 1; d <= window; ++d) {
    const std::int64_t g = f + step * d;
    if (g < 0 || g >= n) return -1;
    if (role[static_cast<std::size_t>(g)] == FalloffRole::source) return g;
  }
  return -1;
}

}  // namespace

double falloff_weight(int distance, int window) {
  DECLASH_ASSERT(distance >= 0 && window >= 0);
  if (distance > window) return 0.0;
  const double x = double(distance) / double(window + 1);
  return 1.0 - x * x * (3.0 - 2.0 * x);
}

void rotation_delta(const float* a, const float* b, double out[3]) {
  log_rotation(multiply(conjugate(load_unit(a)), load_unit(b)), out);
}

float largest_rotation_change(const float* a, const float* b, int joints) {
  double largest = 0.0;
  for (int j = 0; j < joints; ++j) {
    double v[3];
    rotation_delta(a + 4 * j, b + 4 * j, v);
    largest = std::max(largest, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  }
  return static_cast<float>(largest);
}

void blend_corrections(int joints, int window, std::span<const float> original, std::span<float> result,
                       std::span<const FalloffRole> role, std::span<std::uint8_t> moved) {
  const std::size_t n = role.size();
  const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
  DECLASH_ASSERT(original.size() == n * per_frame && result.size() == n * per_frame && moved.size() == n);
  for (std::size_t f = 0; f < n; ++f) {
    moved[f] = 0;
    if (role[f] != FalloffRole::target) continue;
    const auto at = static_cast<std::int64_t>(f);
    const std::int64_t left = nearest_source(role, at, window, -1);
    const std::int64_t right = nearest_source(role, at, window, +1);
    if (left < 0 && right < 0) continue;
    const double wl = left < 0 ? 0.0 : falloff_weight(static_cast<int>(at - left), window);
    const double wr = right < 0 ? 0.0 : falloff_weight(static_cast<int>(right - at), window);
    // close repaired stretches on both sides: interpolate their corrections instead of adding them
    const double norm = std::max(1.0, wl + wr);

    // blended correction of joint j of frame f
    auto correction = [&](int j, double v[3]) {
      v[0] = v[1] = v[2] = 0.0;
      for (const auto& [source, weight] : {std::pair{left, wl}, std::pair{right, wr}}) {
        if (source < 0 || weight == 0.0) continue;
        double d[3];
        const std::size_t base = static_cast<std::size_t>(source) * per_frame + 4 * static_cast<std::size_t>(j);
        rotation_delta(&original[base], &result[base], d);
        for (int c = 0; c < 3; ++c) v[c] += weight * d[c] / norm;
      }
      return v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0;
    };
    // a joint whose correction is exactly 0 keeps its bits; so does a frame where all of them are
    bool any = false;
    for (int j = 1; j < joints; ++j) {
      double v[3];
      if (!correction(j, v)) continue;
      any = true;
      const std::size_t base = f * per_frame + 4 * static_cast<std::size_t>(j);
      const Quatd q = multiply(load_unit(&original[base]), exp_rotation(v));
      result[base] = static_cast<float>(q.w);
      result[base + 1] = static_cast<float>(q.x);
      result[base + 2] = static_cast<float>(q.y);
      result[base + 3] = static_cast<float>(q.z);
    }
    moved[f] = any ? 1 : 0;
  }
}

void smooth_corrections(int joints, std::span<const float> original, std::span<float> result,
                        std::span<float> blended, std::span<const FalloffRole> role, std::span<std::uint8_t> moved) {
  const std::size_t n = role.size();
  const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
  DECLASH_ASSERT(original.size() == n * per_frame && result.size() == n * per_frame && blended.size() >= n * per_frame);
  static constexpr double kKernel[2 * kSmoothingRadius + 1] = {1.0 / 16, 4.0 / 16, 6.0 / 16, 4.0 / 16, 1.0 / 16};
  std::copy(result.begin(), result.end(), blended.begin());
  const auto count = static_cast<std::int64_t>(n);
  for (std::int64_t f = 0; f < count; ++f) {
    const auto at = static_cast<std::size_t>(f);
    if (role[at] == FalloffRole::fixed) continue;
    for (int j = 1; j < joints; ++j) {
      double v[3] = {0.0, 0.0, 0.0};
      bool any = false;
      for (int k = -kSmoothingRadius; k <= kSmoothingRadius; ++k) {
        const std::int64_t g = f + k;
        if (g < 0 || g >= count || role[static_cast<std::size_t>(g)] == FalloffRole::fixed) continue;
        const std::size_t base = static_cast<std::size_t>(g) * per_frame + 4 * static_cast<std::size_t>(j);
        if (std::memcmp(&original[base], &blended[base], 4 * sizeof(float)) == 0) continue;
        double d[3];
        rotation_delta(&original[base], &blended[base], d);
        for (int c = 0; c < 3; ++c) v[c] += kKernel[k + kSmoothingRadius] * d[c];
        any = true;
      }
      const std::size_t base = at * per_frame + 4 * static_cast<std::size_t>(j);
      // no corrected frame nearby: the joint keeps its bits
      if (!any) continue;
      const Quatd q = multiply(load_unit(&original[base]), exp_rotation(v));
      result[base] = static_cast<float>(q.w);
      result[base + 1] = static_cast<float>(q.x);
      result[base + 2] = static_cast<float>(q.y);
      result[base + 3] = static_cast<float>(q.z);
    }
    moved[at] = std::memcmp(&result[at * per_frame], &original[at * per_frame], per_frame * sizeof(float)) != 0 ? 1 : 0;
  }
}

}  // namespace declash::engine
