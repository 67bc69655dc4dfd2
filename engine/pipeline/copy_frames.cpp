#include "engine/pipeline/copy_frames.hpp"

#include <algorithm>
#include <vector>

#include "engine/pipeline/run_summary.hpp"

namespace declash::engine {

void copy_frames(FrameSource& source, FrameSink& sink, std::int64_t shard_frames,
                 const std::function<void(std::int64_t, std::int64_t)>& progress) {
  const std::int64_t total = source.header().num_frames;
  const std::int64_t chunk = std::max<std::int64_t>(1, source.chunk_frames());
  const std::int64_t shard = std::max<std::int64_t>(1, (shard_frames + chunk - 1) / chunk) * chunk;
  FrameBlock block;
  std::vector<FrameStats> stats;  // untouched frames: all clean
  for (std::int64_t begin = 0; begin < total; begin += shard) {
    const std::int64_t count = std::min(shard, total - begin);
    source.read(begin, count, block);
    block.begin = begin;
    stats.resize(static_cast<std::size_t>(count));
    sink.write(block, stats);
    if (progress) progress(begin + count, total);
  }
  RunSummary summary;
  summary.total.frames = total;
  sink.finish(summary);
}

}  // namespace declash::engine
