#pragma once
// In-memory description of a motion dataset and blocks of its frames, independent of any file format.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/skeleton.hpp"

namespace declash::engine {

struct ClipInfo {
  std::string name;
  std::int64_t start = 0;   // first frame in the concatenated frame arrays
  std::int64_t length = 0;  // frames
  float fps = 0.0f;
};

struct MotionHeader {
  SkeletonSpec skeleton;
  std::vector<ClipInfo> clips;            // sorted by start, non-overlapping, within [0, num_frames)
  std::vector<float> clip_joint_offset;   // [K*J*3] per-clip bone offsets, or empty
  // InputChecksum's skeleton part over the skeleton as the source stores it (a file: parent indices,
  // offsets, radii and per-clip offsets in its own types), or empty: then it hashes the values above
  std::optional<std::uint64_t> stored_skeleton_hash;
  std::int64_t num_frames = 0;
  int num_joints() const { return static_cast<int>(skeleton.joint_parent.size()); }
  // values per frame of FrameBlock::joint_position: the skeleton's coordinates (engine/joint_dof.hpp)
  int num_coordinates() const {
    int total = 0;
    coordinate_offsets(skeleton.joint_dof, &total);
    return total;
  }
};

// A contiguous range of frames. Quaternions are (w, x, y, z) whatever the file stores.
struct FrameBlock {
  std::int64_t begin = 0;                // global index of the first frame
  std::int64_t count = 0;                // frames held
  std::vector<float> local_rotation;     // [count][J][4] wxyz
  std::vector<float> root_translation;   // [count][3]
  // [count] InputChecksum::frame_hash of each frame as the source stores it (its own precision and
  // order), or empty: then the checksum hashes the float32 values above. resize() empties it.
  std::vector<std::uint64_t> stored_hash;
  // [count][P] each frame's joint coordinates (engine/joint_dof.hpp: hinge angles, ...) for a skeleton
  // with joint frames, or empty. They describe the same pose as local_rotation; after a repair the
  // pipeline rewrites those of the frames it moved.
  std::vector<double> joint_position;

  // Sizes the arrays for count frames of J joints (and P coordinates); keeps capacity, so reuse
  // allocates nothing.
  void resize(std::int64_t frames, int joints, int coordinates = 0) {
    count = frames;
    stored_hash.clear();
    local_rotation.resize(static_cast<std::size_t>(frames) * static_cast<std::size_t>(joints) * 4);
    root_translation.resize(static_cast<std::size_t>(frames) * 3);
    joint_position.resize(static_cast<std::size_t>(frames) * static_cast<std::size_t>(coordinates));
  }
};

}  // namespace declash::engine
