#pragma once
// BVH files and folders into one in-memory dataset (engine::MotionData): every clip must have the same
// topology (joint names and parents); clips whose bone offsets differ from the first file's get
// per-clip offsets (MotionHeader::clip_joint_offset), the first file's being the skeleton's.

#include <filesystem>
#include <string>
#include <vector>

#include "engine/pipeline/memory_frames.hpp"
#include "io/bvh_source.hpp"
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

// What an import saw beyond the data: the body heights (largest extent of a clip's first frame, meters)
// and, with skip_mismatched, the files left out.
struct BvhImportFacts {
  bool skip_mismatched = false;       // in: skip files whose topology differs from the first, not throw
  double min_height = 1e300, max_height = 0.0;
  std::string min_height_file, max_height_file;
  std::vector<std::string> skipped;   // out: "file (how it differs)"
};

// Reads every source into one dataset, in order; clip k holds source k's frames. Throws io::Error
// naming the file and line for malformed files, and listing the files whose topology differs from the
// first (unless facts->skip_mismatched, which skips and lists them). Warnings (promoted roots,
// implausible heights) are summarised over files into *warnings. *layout, when given, receives every
// clip's source text (/source/bvh), for an export in the files' own layout. Files are read and parsed
// on `threads` worker threads and added in order: the result and the error thrown are the same for any
// number of threads (the first file in order that fails is the one named).
engine::MotionData import_bvh(const std::vector<BvhSource>& sources, const LengthUnit& unit,
                              std::vector<std::string>* warnings = nullptr, BvhImportFacts* facts = nullptr,
                              BvhSourceSet* layout = nullptr, int threads = 1);

// collect_bvh_sources, then import_bvh.
engine::MotionData import_bvh_paths(const std::vector<std::filesystem::path>& inputs, const LengthUnit& unit,
                                    std::vector<std::string>* warnings = nullptr, BvhImportFacts* facts = nullptr,
                                    BvhSourceSet* layout = nullptr, int threads = 1);

// One dataset per topology: its name (root joint, joint count, hash of names and parents, e.g.
// "Hips-31joints-1a2b3c4d", the same for the same topology), its data and the files in it.
struct BvhTopologyDataset {
  std::string name;
  engine::MotionData data;
  std::vector<std::string> files;
  BvhSourceSet layout;  // the clips' source text (/source/bvh)
};
std::string topology_name(const engine::SkeletonSpec& skeleton);
// Every source into the dataset of its topology, topologies in order of first appearance (threads as
// import_bvh).
std::vector<BvhTopologyDataset> import_bvh_by_topology(const std::vector<BvhSource>& sources, const LengthUnit& unit,
                                                       std::vector<std::string>* warnings = nullptr,
                                                       BvhImportFacts* facts = nullptr, int threads = 1);

}  // namespace declash::io
