#pragma once
// Export of clips as BVH: a 6-channel root (Xposition Yposition Zposition Zrotation Yrotation
// Xrotation), "Zrotation Yrotation Xrotation" on every other joint, leaf joints named "<parent>_end"
// whose rotation is identity in every frame of the clip written as End Sites (as the importer names
// them, so names survive a round trip), lengths in the given unit, values with 9 significant digits
// (float precision and a little more). Joints are written depth first, children in index order, so a
// skeleton in that order (every imported BVH is) comes back with the same joint order.

#include <cstddef>
#include <filesystem>
#include <ostream>
#include <vector>

#include "engine/pipeline/memory_frames.hpp"
#include "io/unit.hpp"

namespace declash::io {

// Writes clip `clip` of header as BVH text. frames holds every frame of the clip (frames.begin <=
// start and start + length <= frames.begin + frames.count), e.g. a whole MotionData's frames. Per-clip
// offsets are used when the header has them. Throws io::Error(bad_data) for an invalid header, a clip
// index out of range, frames that do not cover the clip, non-finite or zero quaternions or fps <= 0.
void write_bvh(std::ostream& out, const engine::MotionHeader& header, std::size_t clip,
               const engine::FrameBlock& frames, const LengthUnit& unit = centimeters());

// write_bvh into file, through a temporary file renamed when complete. Throws io::Error(cannot_create)
// or (write_failed) naming the file.
void write_bvh_file(const std::filesystem::path& file, const engine::MotionHeader& header, std::size_t clip,
                    const engine::FrameBlock& frames, const LengthUnit& unit = centimeters());

// Every clip of data as <folder>/<clip name>.bvh (folder created if needed); returns the files in clip order.
std::vector<std::filesystem::path> write_bvh_clips(const std::filesystem::path& folder, const engine::MotionData& data,
                                                   const LengthUnit& unit = centimeters());

}  // namespace declash::io
