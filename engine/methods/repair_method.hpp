#pragma once
// One repair method, in one place: what it needs of a frame's neighbours, how it repairs a batch of
// colliding frames, and how it finishes a span once every colliding frame of it is repaired. BatchEngine
// (engine/batch_engine.cpp) runs every method the same way:
//
//   detect every frame of the span -> repair the colliding ones in compacted batches with kernel()
//   -> classify each (restore it when writes_only_repairs() and it is not repaired) -> finish(span)
//   -> re-detect every frame written, so each status agrees with the written pose.
//
// A new method is a class here (engine/methods/<name>.cpp), its batch kernel
// (engine/methods/<name>_kernel.cpp, compiled once per ISA, one entry in engine/kernel_table_batch.cpp)
// and one row of engine/methods/registry.cpp (its name, help, factory and parameters).

#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "engine/batch_state.hpp"
#include "engine/frame_stats.hpp"
#include "engine/params.hpp"
#include "engine/temporal_falloff.hpp"

namespace declash::engine {

// What the engine offers a method's finish(): the span as it came in and as it stands, and a re-check
// of the frames the method moved there.
class SpanRepair {
 public:
  virtual ~SpanRepair() = default;
  virtual int joints() const = 0;
  // the span's frames as they came in (AoS [n][J][4], wxyz); only when the method needs_original()
  virtual std::span<const float> original() const = 0;
  // the span's frames now: the repaired frames written, the rest as they came in
  virtual std::span<float> rotations() = 0;
  virtual std::span<const FrameStats> stats() const = 0;
  // Re-detects every frame with moved[f] set as it stands in rotations(): a frame that was clean
  // (role target) becomes `smoothed` when it is still at E = 0; one that collides now is repaired again
  // by the method's kernel from where it stands (a clean one that cannot be cleared gets its input bits
  // back and stays `clean`; a repaired one that cannot is restored, `unchanged`).
  virtual void recheck(std::span<const std::uint8_t> moved, std::span<const FalloffRole> role) = 0;
};

class RepairMethod {
 public:
  virtual ~RepairMethod() = default;
  virtual Method id() const = 0;
  // Frames a shard must read on each side of its core so that its core frames come out the same for any
  // sharding (0: every frame is repaired on its own).
  virtual int context_frames() const { return 0; }
  // Meters by which every sphere and capsule radius grows in the model the kernel descends on
  // (BatchModel::inflated); none: the kernel needs no such model.
  virtual std::optional<float> inflation() const { return std::nullopt; }
  // true: a colliding frame the kernel does not bring within the tolerance keeps its input bits
  // (`unchanged`) rather than being written half repaired.
  virtual bool writes_only_repairs() const { return false; }
  // true: finish() reads SpanRepair::original(), so the engine keeps a copy of the span's input.
  virtual bool needs_original() const { return false; }
  // After every colliding frame of a span is repaired (and classified): the method's pass over the
  // whole span, e.g. temporal blending. The span is one clip's frames (or a part of one), in order.
  virtual void finish(SpanRepair& span) { (void)span; }
};

// The method params.method names, configured by params (engine/methods/registry.cpp).
std::unique_ptr<RepairMethod> make_method(const Params& params);

}  // namespace declash::engine
