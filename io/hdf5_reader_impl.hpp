#pragma once
// The state of an open Hdf5Reader, shared with Hdf5Writer, which copies everything the input holds
// besides /frames and the statistics into a derived file. Internal to io/.

#include <memory>
#include <string>

#include "io/direct_rotations.hpp"
#include "io/hdf5_handle.hpp"
#include "io/hdf5_reader.hpp"

namespace declash::io {

struct Hdf5Reader::Impl {
  std::string path;             // as given by the caller; prefixes every error message
  h5::Handle file;              // opened read-only
  h5::Handle rotation;          // /frames/local_rotation [N,J,4], float32 or float64
  h5::Handle translation;       // /frames/root_translation [N,3]
  QuatOrder quat_order = QuatOrder::xyzw;
  FrameLayout layout;
  engine::MotionHeader header;
  std::unique_ptr<DirectRotations> direct;  // null: quaternions are read through libhdf5
};

}  // namespace declash::io
