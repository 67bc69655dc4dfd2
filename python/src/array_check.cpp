#include "array_check.hpp"

#include <oneapi/tbb/info.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/batch_engine.hpp"
#include "engine/pipeline/clip_segments.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/skeleton.hpp"
#include "thread_team.hpp"

namespace py = pybind11;

namespace declash::python {
namespace {

// batches per piece: what one task converts and checks (256 frames of 24 joints: 98 KB, in L2)
constexpr int kBatchesPerPiece = 4;
// how often the calling thread takes the GIL to look for Ctrl-C
constexpr auto kSignalInterval = std::chrono::milliseconds(20);
// frame hashes a calling thread keeps for its next call (8 MB)
constexpr std::size_t kKeptHashes = std::size_t{1} << 20;

using FrameHashLanes = engine::InputChecksum::FrameHashLanes;

// One worker slot's engine and buffers, made by the first piece that slot runs, reused for the rest.
struct Worker {
  std::unique_ptr<engine::BatchEngine> engine;
  std::vector<float> rotations;  // one piece, wxyz AoS
  std::vector<engine::FrameStats> stats;
  std::vector<std::int64_t> hits;
  // this worker's frames per clip (the last entry: frames outside every clip), counts and maxima only:
  // those add up in any order; the energy sums are floating point and are added in frame order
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

std::uint64_t word_at(const float* p) {
  std::uint64_t w;
  std::memcpy(&w, p, sizeof w);
  return w;
}

// Frames [begin, begin + count) of float32 quaternions contiguous within a frame, converted into out
// (wxyz) and hashed (InputChecksum::frame_hash of the converted values) in one pass: each quaternion is
// hashed right after its shuffle, so the hash's multiplies overlap the loads from the caller's array
// (far larger than the caches) instead of re-reading the piece afterwards.
template <bool Xyzw, class RootHash>
void convert_and_hash(const ArrayView& v, int joints, std::int64_t begin, std::int64_t count, float* out,
                      const RootHash& root_hash, std::uint64_t* hash) {
  for (std::int64_t f = 0; f < count; ++f) {
    const char* frame = v.data + (begin + f) * v.strides[0];
    float* q = out + f * joints * 4;
    FrameHashLanes h;
    int j = 0;
    for (; j + 2 <= joints; j += 2) {  // quaternions j (words to lanes 0, 1) and j + 1 (lanes 2, 3)
      detail::copy_quaternion<Xyzw>(frame + j * 16, q + j * 4);
      detail::copy_quaternion<Xyzw>(frame + j * 16 + 16, q + j * 4 + 4);
      h.add_words_01(word_at(q + j * 4), word_at(q + j * 4 + 2));
      h.add_words_23(word_at(q + j * 4 + 4), word_at(q + j * 4 + 6));
    }
    if (j < joints) {
      detail::copy_quaternion<Xyzw>(frame + j * 16, q + j * 4);
      h.add_words_01(word_at(q + j * 4), word_at(q + j * 4 + 2));
    }
    hash[f] = h.finish(root_hash(begin + f));
  }
}

}  // namespace

engine::RunSummary check_arrays(const engine::MotionHeader& header, const engine::SkeletonSpec& shapes,
                                const engine::PairRules& rules, const engine::Params& params, const ArrayView& rotations,
                                const ArrayView* root, bool xyzw, int threads, int batch_frames, CheckOutputs out) {
  const int joints = header.num_joints();
  const std::int64_t frames = header.num_frames;
  const int team = threads > 0 ? threads : std::max(1, tbb::info::default_concurrency());
  const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
  const std::thread::id caller = std::this_thread::get_id();
  auto next_signal_check = std::chrono::steady_clock::now() + kSignalInterval;
  // on the calling thread only: Python's signal handlers run there (Ctrl-C raises KeyboardInterrupt)
  auto check_signals = [&] {
    if (std::this_thread::get_id() != caller || std::chrono::steady_clock::now() < next_signal_check) return;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // stops the other threads
    next_signal_check = std::chrono::steady_clock::now() + kSignalInterval;
  };
  py::gil_scoped_release release;

  const engine::Skeleton base = engine::build_skeleton(shapes, params, rules);
  engine::RunSummary summary = engine::start_summary(base, header.clips.size(), params, false);
  summary.threads = team;
  const std::size_t pairs = summary.pairs.size();
  const int batch = std::max(1, batch_frames);
  const std::int64_t piece = static_cast<std::int64_t>(batch) * kBatchesPerPiece;
  const std::int64_t pieces = (frames + piece - 1) / piece;
  // the input checksum's per-frame hashes, folded in frame order; kept by the calling thread for its
  // next call, so that repeated calls do not fault in fresh pages every time (up to kKeptHashes frames'
  // worth: a larger buffer is released at the end of the call)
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
  auto root_hash = [&](std::int64_t i) {
    if (root == nullptr) return zero_root_hash;
    float t[3];
    for (int c = 0; c < 3; ++c) t[c] = static_cast<float>(root->at(i, c));
    return engine::InputChecksum::root_hash(t, sizeof t);
  };
  const std::size_t rotation_bytes = per_frame * sizeof(float);
  // the caller's frames read where they are: float32 C-contiguous (wxyz, or xyzw through the engine's
  // xyzw gather), aligned
  const bool aligned = reinterpret_cast<std::uintptr_t>(rotations.data) % alignof(float) == 0;
  const bool in_place = aligned && engine_layout(rotations, xyzw, joints);
  const bool in_place_xyzw = aligned && xyzw && engine_layout(rotations, false, joints);
  const bool contiguous = contiguous_quaternions(rotations);
  const engine::ClipSegments segments(header);

  // What the pipeline's writer stage adds up in frame order (the frame hashes into the checksum, the
  // energies into the sums), done on the team as pieces finish: whichever thread holds `fold` takes the
  // finished pieces that come next in frame order; the rest after the join. Adding a zero energy leaves
  // a sum of non-negative terms as it was, so only the colliding frames are added.
  engine::InputChecksum checksum;
  checksum.add_skeleton(header);
  std::vector<std::atomic<std::uint8_t>> done(static_cast<std::size_t>(pieces));
  std::mutex fold;
  std::int64_t folded = 0;  // pieces folded, under `fold`
  auto fold_finished = [&] {
    for (; folded < pieces && done[static_cast<std::size_t>(folded)].load(std::memory_order_acquire) != 0; ++folded) {
      const std::int64_t begin = folded * piece;
      const std::int64_t count = std::min(piece, frames - begin);
      checksum.add_frame_hashes(frame_hash + begin, static_cast<std::size_t>(count));
      segments.for_each(begin, count, [&](std::int64_t first, std::int64_t n, int clip) {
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
    }
  };

  std::vector<Worker> workers(static_cast<std::size_t>(team));
  run_on_threads(team, pieces, [&](std::int64_t k, int slot) {
    check_signals();
    Worker& w = workers[static_cast<std::size_t>(slot)];
    if (!w.engine) {
      w.engine = std::make_unique<engine::BatchEngine>(params, joints, batch);
      if (in_place_xyzw) w.rotations.resize(per_frame);  // one frame, for its hash
      else if (!in_place) w.rotations.resize(static_cast<std::size_t>(piece) * per_frame);
      w.stats.resize(static_cast<std::size_t>(piece));
      w.hits.assign(pairs, 0);
      w.counts.assign(summary.clips.size() + 1, engine::ClipSummary{});
    }
    const std::int64_t begin = k * piece;
    const std::int64_t count = std::min(piece, frames - begin);
    const auto n = static_cast<std::size_t>(count);
    // the caller's memory when the engine can read it there, else this worker's converted copy
    const float* q = w.rotations.data();
    if (in_place_xyzw) {  // hashed as wxyz, a frame at a time through a frame-sized buffer (in L1)
      q = reinterpret_cast<const float*>(rotations.data + begin * rotations.strides[0]);
      for (std::int64_t f = 0; f < count; ++f)
        convert_and_hash<true>(rotations, joints, begin + f, 1, w.rotations.data(), root_hash, frame_hash + begin + f);
    } else if (!in_place && contiguous) {  // float32 quaternions: shuffled and hashed in one pass
      if (xyzw) convert_and_hash<true>(rotations, joints, begin, count, w.rotations.data(), root_hash, frame_hash + begin);
      else convert_and_hash<false>(rotations, joints, begin, count, w.rotations.data(), root_hash, frame_hash + begin);
    } else {  // read in place, or float64 / strided quaternions converted element by element; then hashed
      if (in_place) q = reinterpret_cast<const float*>(rotations.data + begin * rotations.strides[0]);
      else convert_frames(rotations, xyzw, joints, begin, count, w.rotations.data());
      for (std::size_t f = 0; f < n; ++f)
        frame_hash[static_cast<std::size_t>(begin) + f] = engine::InputChecksum::frame_hash(
            q + f * per_frame, rotation_bytes, root_hash(begin + static_cast<std::int64_t>(f)));
    }
    const std::span<engine::FrameStats> stats(w.stats.data(), n);
    if (in_place_xyzw) w.engine->check_xyzw(base, {q, n * per_frame}, stats, w.hits);
    else w.engine->check(base, {q, n * per_frame}, stats, w.hits);
    for (std::size_t f = 0; f < n; ++f) {
      const std::size_t i = static_cast<std::size_t>(begin) + f;
      out.status[i] = static_cast<std::uint8_t>(stats[f].status);
      out.energy[i] = stats[f].before.total;
      out.penetration[i] = stats[f].before.penetration;
    }
    // what the pipeline's writer stage counts (accumulate_frame; its energy sums are the fold's)
    segments.for_each(begin, count, [&](std::int64_t first, std::int64_t m, int clip) {
      engine::ClipSummary& sum = clip >= 0 ? w.counts[static_cast<std::size_t>(clip)] : w.counts.back();
      for (std::int64_t i = first; i < first + m; ++i) engine::accumulate_frame(sum, stats[static_cast<std::size_t>(i - begin)]);
    });
    done[static_cast<std::size_t>(k)].store(1, std::memory_order_release);
    if (fold.try_lock()) {
      const std::lock_guard<std::mutex> lock(fold, std::adopt_lock);
      fold_finished();
    }
  });
  fold_finished();  // the pieces finished after the last fold (every thread has joined)

  summary.input_checksum = checksum.value();
  for (const Worker& w : workers) {
    if (!w.engine) continue;
    for (std::size_t k = 0; k < w.counts.size(); ++k) {
      if (k < summary.clips.size()) add_counts(summary.clips[k], w.counts[k]);
      add_counts(summary.total, w.counts[k]);  // the total: every clip's frames and those outside
    }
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
