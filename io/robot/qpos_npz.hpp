#pragma once
// MuJoCo qpos arrays in .npz, as MuJoCo-based retargeting tools save them: `qpos` float32 or float64
// [T, 7 + n] (root position, root quaternion w x y z, then the joint coordinates in qpos order: one
// per hinge or slide, four per ball) and an optional scalar `fps`. Every member is kept, so an export
// writes the file back with only the changed values of changed frames rewritten.

#include <cstdint>
#include <string>
#include <vector>

#include "io/npz_reader.hpp"
#include "io/npz_writer.hpp"

namespace declash::io {

struct QposClip {
  std::int64_t frames = 0;
  int width = 0;                  // 7 + n
  std::vector<double> values;     // [frames][width] (C order, whatever the file's)
  double fps = 0.0;               // the file's, or 0 without one
  std::vector<NpzEntry> arrays;   // every member as stored, in member order (for /source/npz)
};

// Reads and checks qpos (float, 2-D, `width` columns, every value finite) and fps (one positive number).
// Throws Error(bad_data) naming the file, key, frame and column.
QposClip read_qpos_npz(const NpzReader& npz, int width);

// The `qpos` entry of kept arrays, or nullptr.
NpzEntry* find_qpos(std::vector<NpzEntry>& arrays);

// The values of qpos (checked as read_qpos_npz does, `where` naming it) in C order.
std::vector<double> qpos_values(const NpzEntry& qpos, int width, const std::string& where);

// Writes row values into qpos (its own dtype, byte order and memory order) where changed[frame*width+k].
void set_qpos_values(NpzEntry& qpos, const std::vector<double>& values, const std::vector<std::uint8_t>& changed);

}  // namespace declash::io
