#pragma once
// Writes a declash.motion v1 file as a FrameSink. Output goes to "<path>.tmp-<pid>" and is renamed to
// <path> only in finish(); a writer destroyed before finish() removes its temporary file, so a failed
// or killed run never leaves a file under the final name. Object time tracking is off and every write
// happens in the same order for the same input, so identical content gives identical bytes.

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/pipeline/frame_io.hpp"
#include "engine/pipeline/run_summary.hpp"
#include "io/hdf5_handle.hpp"
#include "io/hdf5_reader.hpp"
#include "io/quat_order.hpp"

namespace declash::io {

enum class WriteMode {
  frames,      // skeleton, clips, frames: what generate and import write
  repaired,    // frames + /stats/frames, /stats/clips, /stats/pairs, /masks, /provenance
  stats_only,  // skeleton, clips and the statistics, no frames: check --frames-out
};

struct WriteOptions {
  WriteMode mode = WriteMode::frames;
  QuatOrder quat_order = QuatOrder::xyzw;
  FrameLayout layout;
  std::string command;     // "generate", "import", "check", "repair": recorded in /provenance
  std::string input_name;  // input file name recorded in /provenance (empty for generate)
  // A new file only: writes more objects (an importer's /source group) into the open file, given the
  // file and the group and dataset creation property lists (no time stamps, so the bytes stay the same).
  std::function<void(h5::Id file, h5::Id gcpl, h5::Id dcpl, const std::string& path)> write_extra;
  // the collision shapes of the run (null: the input's radii stand): their explicit radii replace the
  // input's /skeleton/sphere_radius and /skeleton/capsule_radius in a derived file
  const engine::SkeletonSpec* shapes = nullptr;
  // further /provenance string attributes (name, text): the shapes and pair rules a run used
  std::vector<std::pair<std::string, std::string>> provenance_text;
  // a part of a split run writes frames [frame_begin, frame_end) only (-1: to the last); the datasets keep
  // the whole input's extent, and unwritten chunks are never allocated
  std::int64_t frame_begin = 0;
  std::int64_t frame_end = -1;
};

class Hdf5Writer final : public engine::FrameSink {
 public:
  // A new file from a header (generate, import bvh).
  Hdf5Writer(const std::string& path, const engine::MotionHeader& header, const WriteOptions& options);
  // A file derived from an input: every object and attribute of the input except /frames, /stats,
  // /masks and /provenance is copied as it is; /frames keeps the input's quaternion order, chunking and
  // filters (options.quat_order and options.layout are ignored).
  Hdf5Writer(const std::string& path, const Hdf5Reader& input, const WriteOptions& options);
  // A derived file (repaired or stats_only) copied from the file at copy_from as from an input, without
  // opening it as one: what declash merge writes from a part file (whose frame datasets are sparse, and
  // absent for a check part). header, layout and quat_order are the part's (its /frames plist is copied).
  Hdf5Writer(const std::string& path, const std::string& copy_from, const engine::MotionHeader& header,
             const FrameLayout& layout, QuatOrder quat_order, const WriteOptions& options);
  ~Hdf5Writer() override;
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  // Deflates the block's whole /frames/local_rotation chunks ahead (thread-safe; see io/precompressed_chunks.hpp).
  void prepare(const engine::FrameBlock& block) const override;
  void write(const engine::FrameBlock& block, std::span<const engine::FrameStats> stats) override;
  void finish(const engine::RunSummary& summary) override;
  // The file being written, for objects a command adds beside the frames (import smpl's /source),
  // between construction and finish(); the caller holds an h5::LibraryScope while it uses it.
  std::int64_t file_id() const;
  // A derived file of float64 frames rereads the values a run left unchanged from its input; merge
  // points that reread at the part file that holds the frames written next.
  void reread_unchanged_frames_from(const std::string& source);
  bool rereads_unchanged_frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace declash::io
