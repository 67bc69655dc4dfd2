#pragma once
// The state of an open Hdf5Reader, shared with Hdf5Writer, which copies everything the input holds
// besides /frames and the statistics into a derived file. Internal to io/.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/direct_rotations.hpp"
#include "io/hdf5_handle.hpp"
#include "io/hdf5_reader.hpp"

namespace declash::io {

struct Hdf5Reader::Impl {
  std::string path;             // as given by the caller; prefixes every error message
  h5::Handle file;              // opened read-only
  h5::Handle rotation;          // /frames/local_rotation [N,J,4], float32 or float64
  h5::Handle translation;       // /frames/root_translation [N,3]
  h5::Handle coordinates;       // /frames/joint_position [N,P] (a robot's joint coordinates), or none
  int num_coordinates = 0;      // P when coordinates is open, else 0
  QuatOrder quat_order = QuatOrder::xyzw;
  FrameLayout layout;
  engine::MotionHeader header;
  std::unique_ptr<DirectRotations> direct;  // null: quaternions are read through libhdf5
  // float32 root translations of a file whose quaternions are read directly; null: through libhdf5
  std::unique_ptr<DirectRotations> direct_translation;
  std::size_t rotation_bytes = 4;           // stored element size of /frames/local_rotation: 4 or 8
  std::size_t translation_bytes = 4;        // and of /frames/root_translation
  std::vector<double> wide;                 // float64 rows being read (the serial read stage only)
};

// Rows [begin, begin + count) of a [N, a(, b)] dataset of `rank` dimensions into out, converted by
// libhdf5 to memory_type. Failures throw io::Error(kind) naming context and the frames.
void read_frame_rows(hid_t dataset, hid_t memory_type, std::int64_t begin, std::int64_t count, hsize_t row_a,
                     hsize_t row_b, int rank, void* out, ErrorKind kind, const std::string& context);

}  // namespace declash::io
