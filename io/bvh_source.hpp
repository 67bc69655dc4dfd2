#pragma once
// The source layout of imported BVH files, kept in the dataset (/source/bvh) so an export can give back
// the file as it was written: its HIERARCHY text verbatim (joint names, order, End Sites, offsets as
// written, every joint's channel list), its MOTION header, and every frame's line of values. Frames
// whose quaternions are still the ones the import computed are written back as their original text;
// a frame a repair changed gets new values for the joints it changed, in that joint's own channels and
// rotation order, each written with the decimals of the value it replaces (at least 4).
//
// In the file (all under /source/bvh, variable-length UTF-8 strings, readable with h5py):
//   hierarchy      string [H]  distinct HIERARCHY texts, from the file's first byte up to MOTION
//   clip_hierarchy int32 [K]   which hierarchy clip k was read with
//   motion_header  string [K]  "MOTION" through the "Frame Time:" line, with its line ends
//   file           string [K]  the BVH file clip k came from, as given to import
//   frame_text     uint8 [B]   every frame's line of values as written, each ended by '\n' (a '\r' kept),
//                              in the file's frame order: N lines; deflated, as the values are most of a file
//   attributes: unit (as given to import), meters_per_unit (float64)

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "engine/pipeline/motion.hpp"
#include "io/bvh_reader.hpp"
#include "io/hdf5_handle.hpp"
#include "io/unit.hpp"

namespace declash::io {

struct BvhSourceSet {
  LengthUnit unit;
  std::vector<std::string> hierarchy;         // [H]
  std::vector<std::int32_t> clip_hierarchy;   // [K]
  std::vector<std::string> motion_header;     // [K]
  std::vector<std::string> file;              // [K]
  std::string frame_text;                     // every frame's line, each ended by '\n' (the dataset's bytes)
  std::vector<std::size_t> line_start{0};     // [N + 1]: frame f's line starts at line_start[f]

  // Appends one clip (its frames after those already added), sharing a hierarchy text already held.
  void add(BvhSourceText&& text, const std::string& source_file);
  std::size_t clips() const { return clip_hierarchy.size(); }
  std::size_t frames() const { return line_start.size() - 1; }
  // frame f's line, without its '\n'
  std::string_view frame_line(std::size_t f) const {
    return std::string_view(frame_text).substr(line_start[f], line_start[f + 1] - 1 - line_start[f]);
  }
  // Sets frame_text and the line starts from text (every line ended by '\n').
  void set_frame_text(std::string&& text);
};

// Writes set as /source/bvh into an open file (group and dataset creation property lists given, so the
// caller's time-stamp setting holds), frame_text deflated on `threads` threads. Throws
// io::Error(write_failed) naming path and the object.
void write_bvh_source(h5::Id file, h5::Id gcpl, h5::Id dcpl, const BvhSourceSet& set, const std::string& path,
                      int threads = 1);

// /source/bvh of a file, checked against its clip table; empty when the file has none. Throws
// io::Error(bad_data) naming the dataset when it is malformed or does not match header.
std::optional<BvhSourceSet> read_bvh_source(const std::string& path, const engine::MotionHeader& header);

// What writing one clip in its source layout did.
struct BvhRestoreFacts {
  std::int64_t frames_verbatim = 0;   // written as their original text
  std::int64_t frames_rewritten = 0;  // some joint changed: its values recomputed
  // joints whose rotation changed but whose channels cannot hold a general rotation (fewer than three
  // rotation channels), or "<root> (its translation)" for a root moved along an axis it has no position
  // channel for: their original values are kept, and the change is lost
  std::vector<std::string> unwritable_joints;
};

// Writes clip `clip` of header in the layout of set (which read_bvh_source checked against header).
// frames holds every frame of the clip (as write_bvh). Throws io::Error(bad_data) when the stored text
// no longer parses as BVH or its skeleton differs from the header's.
BvhRestoreFacts write_bvh_source_layout(std::ostream& out, const BvhSourceSet& set, const engine::MotionHeader& header,
                                        std::size_t clip, const engine::FrameBlock& frames);

}  // namespace declash::io
