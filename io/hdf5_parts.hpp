#pragma once
// Part files of a split run (`check --frames-out` / `repair` with `--part K/N`) and what `declash merge`
// reads back from them. A part file has the layout of a whole output (every dataset keeps the input's
// extent; only the part's frames are written, so unwritten chunks take no space) plus:
//   /provenance  part_index, part_count (K, N as text), part_clips, part_frames ("begin:end"),
//                part_input_frames, part_input_clips, part_input_fingerprint, part_skeleton_hash
//   /stats/part/input_frame_hash  uint64 [frames of the part]: InputChecksum::frame_hash of each input
//                frame, from which merge recomputes the whole input's checksum
// Its /provenance input_checksum covers the part's frames only; its /stats/clips and /masks are right for
// the part's own clips only (the others read as clean and empty).

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/pipeline/frame_io.hpp"
#include "engine/pipeline/part_range.hpp"
#include "io/hdf5_writer.hpp"
#include "io/provenance.hpp"
#include "io/quat_order.hpp"
#include "io/stats_reader.hpp"

namespace declash::io {

// A cheap identity of the whole input that every part computes alike: frame and clip counts, the clip
// table, the skeleton's checksum and the hashes of 16 frames spread over the file. (The full checksum
// needs every frame; merge recomputes it from the parts.)
std::uint64_t input_fingerprint(engine::FrameSource& source);

// The /provenance text attributes a part adds (after the run's own).
std::vector<std::pair<std::string, std::string>> part_provenance(const engine::PartRange& part,
                                                                 const engine::MotionHeader& header,
                                                                 std::uint64_t fingerprint, std::uint64_t skeleton_hash);

// A part's file sink: the writer, plus the input frame hashes streamed into /stats/part.
class PartSink final : public engine::FrameSink {
 public:
  PartSink(std::unique_ptr<Hdf5Writer> writer, const std::string& path, std::int64_t frame_begin, std::int64_t frames);
  ~PartSink() override;
  void prepare(const engine::FrameBlock& block) const override;
  void write(const engine::FrameBlock& block, std::span<const engine::FrameStats> stats) override;
  void input_hashes(std::int64_t begin, std::span<const std::uint64_t> hashes) override;
  void finish(const engine::RunSummary& summary) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What a part file says about itself, read and checked for form (bad_data naming the file otherwise).
struct PartInfo {
  std::string path;
  Provenance provenance;
  int index = 0, count = 0;  // 0-based index
  std::int64_t clip_begin = 0, clip_end = 0, frame_begin = 0, frame_end = 0;
  std::int64_t input_frames = 0, input_clips = 0;
  std::string fingerprint, skeleton_hash;  // 16 hex digits each
  bool has_frames = false;                 // repair part (true) or check --frames-out part (false)
  QuatOrder quat_order = QuatOrder::xyzw;  // the file's (and its input's) /frames order
};
PartInfo read_part_info(const std::string& path);

// The chunking and deflate level of a part's /stats/frames (a statistics-only part has no /frames).
FrameLayout stats_layout(const std::string& path);

// Reads a part file's statistics by frame range (global frame indices within the part's range).
class PartStatsReader {
 public:
  explicit PartStatsReader(const PartInfo& part);
  ~PartStatsReader();
  void read_frame_stats(std::int64_t begin, std::int64_t count, engine::FrameStats* out);
  void read_input_hashes(std::int64_t begin, std::int64_t count, std::uint64_t* out);
  // A repair part's frames [begin, begin + count) as the engine holds them (wxyz float32; a float64 file
  // narrowed as the reader narrows it), out.begin = begin; with coordinates > 0 also a robot's
  // /frames/joint_position rows (float64, as written).
  void read_frames(std::int64_t begin, std::int64_t count, int joints, engine::FrameBlock& out, int coordinates = 0);
  // /stats/pairs (names, kinds, counts, rest exclusions, broadphase counters)
  PairStatsColumns read_pairs();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace declash::io
