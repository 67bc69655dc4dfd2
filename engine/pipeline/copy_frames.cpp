#include "engine/pipeline/copy_frames.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <vector>

#include "engine/pipeline/run_summary.hpp"

namespace declash::engine {

void copy_frames(FrameSource& source, FrameSink& sink, std::int64_t shard_frames,
                 const std::function<void(std::int64_t, std::int64_t)>& progress) {
  const std::int64_t total = source.header().num_frames;
  const std::int64_t chunk = std::max<std::int64_t>(1, source.chunk_frames());
  const std::int64_t shard = std::max<std::int64_t>(1, (shard_frames + chunk - 1) / chunk) * chunk;
  // a few blocks at a time: read in order, prepared by the sink on every core (a compressing writer
  // deflates there), then written in order
  const std::size_t group = 2 * static_cast<std::size_t>(tbb::this_task_arena::max_concurrency());
  std::vector<FrameBlock> blocks(group);
  std::vector<FrameStats> stats;  // untouched frames: all clean
  for (std::int64_t begin = 0; begin < total;) {
    std::size_t filled = 0;
    for (; filled < group && begin < total; ++filled, begin += shard) {
      source.read(begin, std::min(shard, total - begin), blocks[filled]);
      blocks[filled].begin = begin;
    }
    tbb::parallel_for(std::size_t{0}, filled, [&](std::size_t i) { sink.prepare(blocks[i]); });
    for (std::size_t i = 0; i < filled; ++i) {
      stats.resize(static_cast<std::size_t>(blocks[i].count));
      sink.write(blocks[i], stats);
      if (progress) progress(blocks[i].begin + blocks[i].count, total);
    }
  }
  RunSummary summary;
  summary.total.frames = total;
  sink.finish(summary);
}

}  // namespace declash::engine
