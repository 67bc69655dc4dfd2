#pragma once
// Reads the statistics a check (--frames-out) or repair wrote (README, "File format"): /stats/frames,
// /stats/clips, /stats/pairs and /masks, as plain columns for the HTML report. Every column is checked
// for its class and length (N frames, K clips, P pairs); a missing or mis-shaped one is bad data naming
// the file and the dataset.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/frame_stats.hpp"
#include "engine/pipeline/motion.hpp"
#include "engine/skeleton.hpp"

namespace declash::io {

struct ClipStatsColumns {  // [K] each
  std::vector<std::int64_t> frames, colliding_before, colliding_after;
  std::array<std::vector<std::int64_t>, engine::kFrameStatusCount> status_count;  // by FrameStatus
  std::vector<double> energy_before, energy_after;                               // m^2
  std::vector<float> max_penetration_before, max_penetration_after;              // m
};

struct PairStatsColumns {  // [P] each
  std::vector<std::string> name;
  std::vector<std::uint8_t> capsule;  // 1: bones a, b (child joints); 0: joint spheres a, b
  std::vector<std::int32_t> a, b;
  std::vector<std::int64_t> frames_before, frames_after;
  std::vector<std::string> rest_excluded;
  std::int64_t broadphase_tested = 0, broadphase_culled = 0;
};

struct StoredStats {
  engine::MotionHeader header;  // skeleton and clips; num_frames = N of /stats/frames
  bool has_frames = false;      // false for a check --frames-out file (statistics only)
  ClipStatsColumns clips;
  PairStatsColumns pairs;
  std::array<std::vector<std::string>, 3> masks;  // /masks/clean, /masks/repaired, /masks/unresolved
};

// The per-frame columns of /stats/frames for frames [begin, begin + count): one block of a stream, its
// buffers reused from block to block, so that a report never holds (or first-touches) a whole column.
struct FrameStatsBlock {  // [count] each
  std::int64_t begin = 0, count = 0;
  std::vector<float> energy_before, energy_after;            // m^2
  std::vector<float> penetration_before, penetration_after;  // deepest, m
  std::vector<float> rotation_change;                        // rad
  std::vector<std::uint8_t> status;                          // engine::FrameStatus values (checked)
};

// Opens the six per-frame columns of a file read_stored_stats has validated (N = frames) and reads them
// block by block: the float columns with io::DirectRotations (pread, libdeflate) where it proves it reads
// what H5Dread would, the others as one libhdf5 hyperslab per column.
class FrameStatsReader {
 public:
  FrameStatsReader(const std::string& path, std::int64_t frames);
  ~FrameStatsReader();
  FrameStatsReader(const FrameStatsReader&) = delete;
  FrameStatsReader& operator=(const FrameStatsReader&) = delete;
  // Frames [begin, begin + count) into out (resized to count). Throws io::Error (bad data) naming the
  // dataset on a read error, or the frame whose status is not a FrameStatus.
  void read(std::int64_t begin, std::int64_t count, FrameStatsBlock& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// How read_stored_stats treats the six per-frame columns of /stats/frames (their data is read with
// FrameStatsReader, block by block).
enum class FrameColumns {
  shape_only,   // each checked for its class and length N
  chunk_index,  // also each one's chunk index walked (H5Dget_num_chunks parses every index node): what the
                // preflight child parses before the report reads them
};

// Replaces skel's pair tables with the pairs a run tested, as /stats/pairs of the file at path lists
// them (spheres, then capsules, in index order): a run's pair rules also depend on its data (rigid pairs
// found in sampled frames) and flags (--exclude-pair, --pairs), which /provenance does not hold in full.
// Throws io::Error (bad data) naming the dataset for a list out of that order or a capsule of the root.
void use_stored_pairs(engine::Skeleton& skel, const PairStatsColumns& pairs, const std::string& path);

// Everything above from the file at path. Throws io::Error (bad_data) naming the dataset when a column
// is missing or has the wrong class or length; missing_input when the file cannot be read.
StoredStats read_stored_stats(const std::string& path, FrameColumns frame_columns);

}  // namespace declash::io
