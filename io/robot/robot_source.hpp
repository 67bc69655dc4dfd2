#pragma once
// The source layout of imported joint-angle motion files, kept in the dataset so `export robot` gives
// the files back: /source/robot (variable-length UTF-8 strings, readable with h5py)
//   file       string [K]  the motion file clip k came from, as given to import
//   layout     string [K]  "csv" or "npz"
//   tail       string [K]  a CSV's text after its last row (its final line end), "" for npz
//   column_coordinate int32 [n]  where file column 7 + k goes in /frames/joint_position
//   frame_text uint8 [B]   every CSV clip's rows as written, each ended by '\n' (a '\r' kept), in frame
//                          order (npz clips have none: their arrays are /source/npz/<clip>); deflated
//   attributes: model (the description file given to import), model_name
// Export writes the kept row of every frame whose values are still the ones import made of it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/pipeline/motion.hpp"
#include "io/hdf5_handle.hpp"
#include "io/npz_writer.hpp"

namespace declash::io {

struct RobotSourceSet {
  std::string model;
  std::string model_name;
  std::vector<std::int32_t> column_coordinate;  // [n]
  std::vector<std::string> file;                 // [K]
  std::vector<std::string> layout;               // [K]
  std::vector<std::string> tail;                 // [K]
  std::vector<std::string> frame_line;           // rows of the CSV clips, in frame order
  // first entry of clip k in frame_line (CSV clips), filled by read_robot_source
  std::vector<std::int64_t> first_line;
};

// Writes set as /source/robot into an open file (the caller holds an h5::LibraryScope). Throws
// io::Error(write_failed) naming path and the object.
void write_robot_source(h5::Id file, const RobotSourceSet& set, const std::string& path);

// /source/robot of a file, checked against its clip table; nullopt when the file has none. Throws
// io::Error(bad_data) naming the dataset when it is malformed or does not match header.
std::optional<RobotSourceSet> read_robot_source(const std::string& path, const engine::MotionHeader& header);

// The kept arrays of every .npz clip ([K], empty for CSV clips) from /source/npz/<clip>. Throws
// io::Error(bad_data) naming the group when a .npz clip has none.
std::vector<std::vector<NpzEntry>> read_robot_npz_arrays(const std::string& path, const engine::MotionHeader& header,
                                                         const RobotSourceSet& set);

}  // namespace declash::io
