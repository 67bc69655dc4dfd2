#pragma once
// The abstract frame source and sink the pipeline runs between. io/ implements them for HDF5 and BVH;
// tests implement them in memory. Calls come from the pipeline's serial stages, one at a time per
// object, in frame order; only FrameSource::finish_read runs in the parallel stage.

#include <cstdint>
#include <span>

#include "engine/frame_stats.hpp"
#include "engine/pipeline/motion.hpp"

namespace declash::engine {

struct RunSummary;  // engine/pipeline/run_summary.hpp

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const MotionHeader& header() const = 0;
  // Preferred shard alignment in frames (the HDF5 chunk length); shards are multiples of it.
  virtual std::int64_t chunk_frames() const = 0;
  // Fills out with frames [begin, begin + count), resizing it. Throws on I/O failure or bad data.
  virtual void read(std::int64_t begin, std::int64_t count, FrameBlock& out) = 0;
  // read() split in two for the pipeline: start_read in the serial stage, in frame order, then
  // finish_read on the same block in the parallel stage, concurrently for different blocks (so it must
  // be thread-safe). A source that can read part of a block from any thread defers that part.
  virtual void start_read(std::int64_t begin, std::int64_t count, FrameBlock& out) { read(begin, count, out); }
  virtual void finish_read(FrameBlock& out) const { (void)out; }
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Called with each block before write(block), on a worker thread, concurrently for different blocks
  // (so it must be thread-safe): a sink may do there what does not need the serial order (compression).
  virtual void prepare(const FrameBlock& block) const { (void)block; }
  // Frames [block.begin, block.begin + block.count) and their stats, in order, each exactly once.
  virtual void write(const FrameBlock& block, std::span<const FrameStats> stats) = 0;
  // After each write: InputChecksum::frame_hash of each of the same frames as read (before any repair),
  // for a sink that records them (a part file, so that merge can recompute the whole input's checksum).
  virtual void input_hashes(std::int64_t begin, std::span<const std::uint64_t> hashes) {
    (void)begin;
    (void)hashes;
  }
  // Called once after the last write with everything the statistics need; the sink commits here
  // (for a file: write statistics, close, rename the temporary into place).
  virtual void finish(const RunSummary& summary) = 0;
};

}  // namespace declash::engine
