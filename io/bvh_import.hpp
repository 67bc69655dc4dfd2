#pragma once
// BVH files and folders into one in-memory dataset (engine::MotionData): every clip must have the same
// topology (joint names and parents); clips whose bone offsets differ from the first file's get
// per-clip offsets (MotionHeader::clip_joint_offset), the first file's being the skeleton's.

#include <filesystem>
#include <string>
#include <vector>

#include "engine/pipeline/memory_frames.hpp"
#include "io/unit.hpp"

namespace declash::io {

// One BVH file to import and the clip name it gets.
struct BvhSource {
  std::filesystem::path file;
  std::string clip_name;
};

// Clip name from a path relative to the given folder (or a bare file name): extension dropped,
// '/' (and '\') replaced by '_', e.g. "xia/angry_13_000.bvh" -> "xia_angry_13_000".
std::string bvh_clip_name(const std::filesystem::path& relative);

// Expands inputs (files, or folders searched recursively for *.bvh, any case, sorted by relative path)
// into the files to import, in order. Throws io::Error(missing_input) for a missing input or a folder
// without BVH files, and io::Error(bad_data) when two files would get the same clip name.
std::vector<BvhSource> collect_bvh_sources(const std::vector<std::filesystem::path>& inputs);

// Reads every source into one dataset, in order; clip k holds source k's frames. Throws io::Error
// naming the file and line for malformed files, and listing the files whose topology differs from the
// first. Warnings (promoted roots, implausible heights) are summarised over files into *warnings.
engine::MotionData import_bvh(const std::vector<BvhSource>& sources, const LengthUnit& unit,
                              std::vector<std::string>* warnings = nullptr);

// collect_bvh_sources, then import_bvh.
engine::MotionData import_bvh_paths(const std::vector<std::filesystem::path>& inputs, const LengthUnit& unit,
                                    std::vector<std::string>* warnings = nullptr);

}  // namespace declash::io
