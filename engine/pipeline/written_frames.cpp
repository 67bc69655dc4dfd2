#include "engine/pipeline/written_frames.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace declash::engine {
namespace {

[[noreturn]] void refuse(std::int64_t frame, const std::string& what) {
  throw std::logic_error("frame " + std::to_string(frame) + " would be written with " + what +
                         " although it was valid on input (a bug in the engine)");
}

}  // namespace

void check_written_frames(const FrameBlock& block, std::span<const FrameStats> stats, const Params& params) {
  const std::size_t frames = static_cast<std::size_t>(block.count);
  if (stats.size() != frames) throw std::logic_error("written block and its stats differ in length");
  if (frames == 0) return;
  const std::size_t joints = block.local_rotation.size() / (frames * 4);
  // the validity band of the input, computed exactly as the input validation does (float, same order),
  // so a clean frame that passed it on input passes it here
  const float low = 1.0f - params.quat_norm_tolerance, high = 1.0f + params.quat_norm_tolerance;
  for (std::size_t f = 0; f < frames; ++f) {
    if (stats[f].status == FrameStatus::invalid) continue;
    const std::int64_t frame = block.begin + static_cast<std::int64_t>(f);
    for (std::size_t c = 0; c < 3; ++c)
      if (!std::isfinite(block.root_translation[f * 3 + c])) refuse(frame, "a non-finite root translation");
    for (std::size_t j = 0; j < joints; ++j) {
      const float* q = &block.local_rotation[(f * joints + j) * 4];
      for (std::size_t c = 0; c < 4; ++c)
        if (!std::isfinite(q[c])) refuse(frame, "a non-finite quaternion at joint " + std::to_string(j));
      const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      const bool accepted = params.renormalize ? norm > 0.0f && std::isfinite(norm) : norm >= low && norm <= high;
      if (!accepted) refuse(frame, "a quaternion of norm " + std::to_string(double(norm)) + " at joint " + std::to_string(j));
    }
  }
}

}  // namespace declash::engine
