#pragma once
// Streams every frame of a source into a sink unchanged (generate, import): a few shards at a time, read
// and written in order, with the sink's prepare() run on every core in between (reused buffers), then
// finishes the sink with an empty summary.

#include <cstdint>
#include <functional>

#include "engine/pipeline/frame_io.hpp"

namespace declash::engine {

// progress(done, total) after each shard, if given.
void copy_frames(FrameSource& source, FrameSink& sink, std::int64_t shard_frames,
                 const std::function<void(std::int64_t, std::int64_t)>& progress = {});

}  // namespace declash::engine
