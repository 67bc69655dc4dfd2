#pragma once
// Which shard the calling thread is computing, for a crash report (cli/crash_guard.hpp): a crash in the
// compute stage is a bug in declash, and the report names the frames it was working on. One RAII line
// in run_pipeline's compute stage sets it. The marker is a constant-initialised thread_local of plain
// integers, so that a signal handler may read it.

#include <atomic>
#include <cstdint>

namespace declash::engine {

struct ShardMarker {
  std::int64_t begin = 0;  // first frame of the shard's core range
  std::int64_t count = 0;  // frames in it
  bool active = false;     // false: this thread is not computing a shard
};

// this thread's shard, read by signal handlers
inline constinit thread_local ShardMarker current_shard{};

// A test hook (fault injection, cli/fault_injection.hpp): called as each shard's compute begins.
using ShardFaultHook = void (*)(std::int64_t begin, std::int64_t count);
inline constinit std::atomic<ShardFaultHook> shard_fault_hook{nullptr};

// Marks the calling thread as computing frames [begin, begin + count) for the scope's lifetime.
class ComputingShard {
 public:
  ComputingShard(std::int64_t begin, std::int64_t count) {
    current_shard = {begin, count, true};
    if (const ShardFaultHook fault = shard_fault_hook.load(std::memory_order_relaxed)) fault(begin, count);
  }
  ~ComputingShard() { current_shard.active = false; }
  ComputingShard(const ComputingShard&) = delete;
  ComputingShard& operator=(const ComputingShard&) = delete;
};

}  // namespace declash::engine
