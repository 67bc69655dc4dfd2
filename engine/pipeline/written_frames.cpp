#include "engine/pipeline/written_frames.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace declash::engine {
namespace {

[[noreturn]] void refuse(std::int64_t frame, const std::string& what) {
  throw std::logic_error("frame " + std::to_string(frame) + " would be written with " + what +
                         " although it was valid on input (a bug in the engine)");
}

// The band a written quaternion's norm must fall in, and whether a frame passes, without a branch per
// value: a non-finite component makes the norm NaN or infinite, which falls outside either band, so this
// accepts exactly what the per-value checks below accept (the loop vectorises; they name the failure).
struct NormBand {
  float low, high;
};

NormBand norm_band(const Params& params) {
  if (params.renormalize) return {std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max()};
  return {1.0f - params.quat_norm_tolerance, 1.0f + params.quat_norm_tolerance};
}

bool frame_passes(const float* root, const float* q, std::size_t joints, NormBand band) {
  int outside = 0;
  for (std::size_t c = 0; c < 3; ++c) outside |= !(root[c] - root[c] == 0.0f);  // true for inf and NaN
  for (std::size_t j = 0; j < joints; ++j) {
    const float* p = q + 4 * j;
    const float norm = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    outside |= !(norm >= band.low) | !(norm <= band.high);
  }
  return outside == 0;
}

// throws the error that names what is wrong with a frame that did not pass
void refuse_frame(std::int64_t frame, const float* root, const float* quats, std::size_t joints, const Params& params) {
  // the validity band of the input, computed exactly as the input validation does (float, same order),
  // so a clean frame that passed it on input passes it here
  const float low = 1.0f - params.quat_norm_tolerance, high = 1.0f + params.quat_norm_tolerance;
  for (std::size_t c = 0; c < 3; ++c)
    if (!std::isfinite(root[c])) refuse(frame, "a non-finite root translation");
  for (std::size_t j = 0; j < joints; ++j) {
    const float* q = quats + j * 4;
    for (std::size_t c = 0; c < 4; ++c)
      if (!std::isfinite(q[c])) refuse(frame, "a non-finite quaternion at joint " + std::to_string(j));
    const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const bool accepted = params.renormalize ? norm > 0.0f && std::isfinite(norm) : norm >= low && norm <= high;
    if (!accepted) refuse(frame, "a quaternion of norm " + std::to_string(double(norm)) + " at joint " + std::to_string(j));
  }
  throw std::logic_error("frame " + std::to_string(frame) + " failed the written-frame check but no value in it did");
}

}  // namespace

void check_written_frames(const FrameBlock& block, std::span<const FrameStats> stats, const Params& params) {
  const std::size_t frames = static_cast<std::size_t>(block.count);
  if (stats.size() != frames) throw std::logic_error("written block and its stats differ in length");
  if (frames == 0) return;
  const std::size_t joints = block.local_rotation.size() / (frames * 4);
  const NormBand band = norm_band(params);
  for (std::size_t f = 0; f < frames; ++f) {
    if (stats[f].status == FrameStatus::invalid) continue;
    const float* root = &block.root_translation[f * 3];
    const float* quats = &block.local_rotation[f * joints * 4];
    if (!frame_passes(root, quats, joints, band))
      refuse_frame(block.begin + static_cast<std::int64_t>(f), root, quats, joints, params);
  }
}

}  // namespace declash::engine
