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
// frame hashes a calling thread keeps for its next call (8 MB)
constexpr std::size_t kKeptHashes = std::size_t{1} << 20;

// One worker slot's engine and buffers, made by the first piece that slot runs, reused for the rest.
struct Worker {
  std::unique_ptr<engine::BatchEngine> engine;
  std::vector<float> rotations;  // one piece, wxyz AoS
  std::vector<engine::FrameStats> stats;
  std::vector<std::int64_t> hits;
  // this worker's frames per clip (the last entry: all frames), counts and maxima only: those add up in
  // any order; the energy sums are floating point and are added in frame order afterwards
  std::vector<engine::ClipSummary> counts;
};

// The order-independent parts of `part` into `sum`: the counts and the maxima (no energy sums).
void add_counts(engine::ClipSummary& sum, const engine::ClipSummary& part) {
  sum.frames += part.frames;
  sum.colliding_before += part.colliding_before;
  sum.colliding_after += part.colliding_after;
  for (std::size_t k = 0; k < sum.status_count.size(); ++k) sum.status_count[k] += part.status_count[k];
  sum.max_penetration_before = std::max(sum.max_penetration_before, part.max_penetration_before);
  sum.max_penetration_after = std::max(sum.max_penetration_after, part.max_penetration_after);
  sum.after_within_0p1mm += part.after_within_0p1mm;
  sum.after_within_1mm += part.after_within_1mm;
  sum.after_zero_energy += part.after_zero_energy;
}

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
  // (up to kKeptHashes frames' worth: a larger buffer is released at the end of the call)
  thread_local std::vector<std::uint64_t> hash_buffer;
  if (hash_buffer.size() < static_cast<std::size_t>(frames)) {
    hash_buffer.clear();
    hash_buffer.shrink_to_fit();
    hash_buffer.resize(static_cast<std::size_t>(frames));
  }
  std::uint64_t* const frame_hash = hash_buffer.data();
  struct ReleaseLarge {  // also when the call is interrupted
    ~ReleaseLarge() {
      if (hash_buffer.size() > kKeptHashes) std::vector<std::uint64_t>().swap(hash_buffer);
    }
  } release_large;
  const float zeros[3] = {0.0f, 0.0f, 0.0f};
  const std::uint64_t zero_root_hash = engine::InputChecksum::root_hash(zeros, sizeof zeros);
  const std::size_t rotation_bytes = static_cast<std::size_t>(joints) * 4 * sizeof(float);
  const bool in_place = engine_layout(rotations, xyzw, joints) &&
                        reinterpret_cast<std::uintptr_t>(rotations.data) % alignof(float) == 0;

  const engine::ClipSegments segments(header);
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
          w.counts.assign(summary.clips.size() + 1, engine::ClipSummary{});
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
        // what the pipeline's writer stage counts (accumulate_frame; its energy sums are redone below)
        segments.for_each(begin, count, [&](std::int64_t first, std::int64_t m, int clip) {
          for (std::int64_t i = first; i < first + m; ++i) {
            const engine::FrameStats& st = stats[static_cast<std::size_t>(i - begin)];
            if (clip >= 0) engine::accumulate_frame(w.counts[static_cast<std::size_t>(clip)], st);
            engine::accumulate_frame(w.counts.back(), st);
          }
        });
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

  // the input checksum: the frame hashes in frame order
  engine::InputChecksum checksum;
  checksum.add_skeleton(header);
  checksum.add_frame_hashes(frame_hash, static_cast<std::size_t>(frames));
  summary.input_checksum = checksum.value();
  // the energy sums in frame order, as the writer stage adds them; adding a zero energy leaves a sum of
  // non-negative terms as it was, so only the colliding frames are added
  segments.for_each(0, frames, [&](std::int64_t first, std::int64_t n, int clip) {
    for (std::int64_t i = first; i < first + n; ++i) {
      const float e = out.energy[i];
      if (e == 0.0f) continue;
      if (clip >= 0) {
        summary.clips[static_cast<std::size_t>(clip)].energy_before += static_cast<double>(e);
        summary.clips[static_cast<std::size_t>(clip)].energy_after += static_cast<double>(e);
      }
      summary.total.energy_before += static_cast<double>(e);
      summary.total.energy_after += static_cast<double>(e);
    }
  });
  for (const Worker& w : workers) {
    if (!w.engine) continue;
    for (std::size_t k = 0; k < summary.clips.size(); ++k) add_counts(summary.clips[k], w.counts[k]);
    add_counts(summary.total, w.counts.back());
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
