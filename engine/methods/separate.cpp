// Method separate (issue 7): each colliding frame descends on the energy with every reach grown by the
// margin until it clears it (engine/methods/separate_kernel.cpp), a frame it cannot repair keeps its input
// bits, and the span finishes temporally: each repaired frame's per-joint correction is blended into its
// clean neighbours with a smoothstep falloff over falloff_frames frames, the corrections are smoothed with
// a 1-4-6-4-1 pass, and the engine re-checks (and polishes) every frame that moved
// (engine/temporal_falloff.hpp). Frame f depends on frames within falloff_frames + kSmoothingRadius.

#include <vector>

#include "engine/methods/registry.hpp"

namespace declash::engine {
namespace {

class SeparateMethod final : public RepairMethod {
 public:
  explicit SeparateMethod(const SeparateSettings& settings) : settings_(settings) {}

  Method id() const override { return Method::separate; }
  int context_frames() const override {
    // the falloff reaches falloff_frames frames, the smoothing pass after it kSmoothingRadius more
    return settings_.falloff_frames > 0 ? settings_.falloff_frames + kSmoothingRadius : 0;
  }
  std::optional<float> inflation() const override { return 0.5f * settings_.margin; }
  bool writes_only_repairs() const override { return true; }
  bool needs_original() const override { return settings_.falloff_frames > 0; }

  void finish(SpanRepair& span) override {
    if (settings_.falloff_frames <= 0) return;
    const std::span<const FrameStats> stats = span.stats();
    const std::size_t n = stats.size();
    const std::size_t frame_floats = static_cast<std::size_t>(span.joints()) * 4;
    // grown to the largest span seen, then reused (a pipeline worker allocates them for its first shard)
    if (role_.size() < n) {
      role_.resize(n);
      moved_.resize(n);
    }
    if (blended_.size() < n * frame_floats) blended_.resize(n * frame_floats);
    for (std::size_t f = 0; f < n; ++f) {
      const FrameStatus status = stats[f].status;
      role_[f] = status == FrameStatus::invalid ? FalloffRole::fixed
                 : status == FrameStatus::clean ? FalloffRole::target : FalloffRole::source;
    }
    const std::span<const FalloffRole> role(role_.data(), n);
    const std::span<std::uint8_t> moved(moved_.data(), n);
    blend_corrections(span.joints(), settings_.falloff_frames, span.original(), span.rotations(), role, moved);
    smooth_corrections(span.joints(), span.original(), span.rotations(),
                       std::span<float>(blended_.data(), n * frame_floats), role, moved);
    span.recheck(moved, role);
  }

 private:
  SeparateSettings settings_;
  std::vector<float> blended_;  // scratch of the smoothing pass
  std::vector<FalloffRole> role_;
  std::vector<std::uint8_t> moved_;
};

}  // namespace

std::unique_ptr<RepairMethod> make_separate_method(const Params& params) {
  return std::make_unique<SeparateMethod>(params);
}

}  // namespace declash::engine
