#include "array_check.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "engine/batch_engine.hpp"
#include "engine/pipeline/clip_segments.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/skeleton.hpp"

namespace py = pybind11;

namespace declash::python {
namespace {

// batches per piece: what one task converts and checks (256 frames of 24 joints: 98 KB, in L2)
constexpr int kBatchesPerPiece = 4;
// how often the calling thread takes the GIL to look for Ctrl-C
constexpr auto kSignalInterval = std::chrono::milliseconds(20);

// One worker slot's engine and buffers, made by the first piece that slot runs, reused for the rest.
struct Worker {
  std::unique_ptr<engine::BatchEngine> engine;
  std::vector<float> rotations;  // one piece, wxyz AoS
  std::vector<engine::FrameStats> stats;
  std::vector<std::int64_t> hits;
};

}  // namespace

engine::RunSummary check_arrays(const engine::MotionHeader& header, const engine::SkeletonSpec& shapes,
                                const engine::PairRules& rules, const engine::Params& params, const ArrayView& rotations,
                                const ArrayView* root, bool xyzw, int threads, int batch_frames, CheckOutputs out) {
  const int joints = header.num_joints();
  const std::int64_t frames = header.num_frames;
  const engine::Skeleton base = engine::build_skeleton(shapes, params, rules);
  engine::RunSummary summary = engine::start_summary(base, header.clips.size(), params, false);
  const std::size_t pairs = summary.pairs.size();
  const int batch = std::max(1, batch_frames);
  const std::int64_t piece = static_cast<std::int64_t>(batch) * kBatchesPerPiece;
  const std::int64_t pieces = (frames + piece - 1) / piece;
  const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
  // the input checksum's per-frame hashes, folded in frame order at the end; kept by the calling thread
  // for its next call, so that repeated calls do not fault in fresh pages every time
  thread_local std::vector<std::uint64_t> hash_buffer;
  if (hash_buffer.size() < static_cast<std::size_t>(frames)) {
    hash_buffer.clear();
    hash_buffer.shrink_to_fit();
    hash_buffer.resize(static_cast<std::size_t>(frames));
  }
  std::uint64_t* const frame_hash = hash_buffer.data();
  const float zeros[3] = {0.0f, 0.0f, 0.0f};
  const std::uint64_t zero_root_hash = engine::InputChecksum::root_hash(zeros, sizeof zeros);
  const std::size_t rotation_bytes = static_cast<std::size_t>(joints) * 4 * sizeof(float);
  const bool in_place = engine_layout(rotations, xyzw, joints) &&
                        reinterpret_cast<std::uintptr_t>(rotations.data) % alignof(float) == 0;

  const std::thread::id caller = std::this_thread::get_id();
  auto next_signal_check = std::chrono::steady_clock::now() + kSignalInterval;
  std::vector<Worker> workers;
  {
    py::gil_scoped_release release;
    // the workers are joined before returning, so a later fork (the HDF5 preflight) finds none
    tbb::task_scheduler_handle scheduler{tbb::attach{}};
    {  // the arena ends before finalize, which waits for its workers
      tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
      workers.resize(static_cast<std::size_t>(arena.max_concurrency()));
      summary.threads = arena.max_concurrency();
      auto run_piece = [&](std::int64_t k) {
        if (std::this_thread::get_id() == caller && std::chrono::steady_clock::now() >= next_signal_check) {
          py::gil_scoped_acquire gil;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // cancels the other pieces
          next_signal_check = std::chrono::steady_clock::now() + kSignalInterval;
        }
        Worker& w = workers[static_cast<std::size_t>(tbb::this_task_arena::current_thread_index())];
        if (!w.engine) {
          w.engine = std::make_unique<engine::BatchEngine>(params, joints, batch);
          if (!in_place) w.rotations.resize(static_cast<std::size_t>(piece) * per_frame);
          w.stats.resize(static_cast<std::size_t>(piece));
          w.hits.assign(pairs, 0);
        }
        const std::int64_t begin = k * piece;
        const std::int64_t count = std::min(piece, frames - begin);
        const auto n = static_cast<std::size_t>(count);
        // the caller's memory when it is the engine's layout, else this worker's converted copy
        const float* q = w.rotations.data();
        if (in_place) q = reinterpret_cast<const float*>(rotations.data + begin * rotations.strides[0]);
        else convert_frames(rotations, xyzw, joints, begin, count, w.rotations.data());
        for (std::size_t f = 0; f < n; ++f) {
          const std::int64_t i = begin + static_cast<std::int64_t>(f);
          std::uint64_t root_hash = zero_root_hash;
          if (root != nullptr) {
            float t[3];
            for (int c = 0; c < 3; ++c) t[c] = static_cast<float>(root->at(i, c));
            root_hash = engine::InputChecksum::root_hash(t, sizeof t);
          }
          frame_hash[i] = engine::InputChecksum::frame_hash(q + f * per_frame, rotation_bytes, root_hash);
        }
        const std::span<engine::FrameStats> stats(w.stats.data(), n);
        w.engine->check(base, {q, n * per_frame}, stats, w.hits);
        for (std::size_t f = 0; f < n; ++f) {
          const std::size_t i = static_cast<std::size_t>(begin) + f;
          out.status[i] = static_cast<std::uint8_t>(stats[f].status);
          out.energy[i] = stats[f].before.total;
          out.penetration[i] = stats[f].before.penetration;
        }
      };
      arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, pieces, 1),
                          [&](const tbb::blocked_range<std::int64_t>& r) {
                            for (std::int64_t k = r.begin(); k != r.end(); ++k) run_piece(k);
                          },
                          tbb::simple_partitioner{});
      });
    }
    (void)tbb::finalize(scheduler, std::nothrow);
  }

  // what the pipeline's writer stage adds up, in frame order (the energy sums are floating point)
  engine::InputChecksum checksum;
  checksum.add_skeleton(header);
  for (std::int64_t i = 0; i < frames; ++i) checksum.add_frame_hash(frame_hash[i]);
  summary.input_checksum = checksum.value();
  engine::ClipSegments(header).for_each(0, frames, [&](std::int64_t first, std::int64_t n, int clip) {
    for (std::int64_t i = first; i < first + n; ++i) {
      engine::FrameStats s;
      s.status = static_cast<engine::FrameStatus>(out.status[i]);
      s.before.total = out.energy[i];
      s.before.penetration = out.penetration[i];
      s.after = s.before;
      if (clip >= 0) engine::accumulate_frame(summary.clips[static_cast<std::size_t>(clip)], s);
      engine::accumulate_frame(summary.total, s);
    }
  });
  for (const Worker& w : workers) {
    if (!w.engine) continue;
    for (std::size_t k = 0; k < pairs; ++k) {
      summary.pairs[k].frames_before += w.hits[k];
      summary.pairs[k].frames_after += w.hits[k];
    }
    const engine::BroadphaseCounters c = w.engine->broadphase_counters();
    summary.broadphase.tested += c.tested;
    summary.broadphase.culled += c.culled;
  }
  return summary;
}

}  // namespace declash::python
