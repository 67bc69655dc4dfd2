#pragma once
// SMPL-family .npz clips (AMASS SMPL+H, AMASS SMPL-X, AIST++) into SMPL's 24-joint body: a cheap scan
// of each file's headers (layout, frames, frame rate, bone offsets) to build the dataset's header, then
// a full read per clip into quaternions, root translations and every array of the file (for /source).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/npz_reader.hpp"
#include "io/npz_writer.hpp"
#include "io/smpl_body_model.hpp"
#include "io/smpl_layout.hpp"

namespace declash::io {

struct SmplSource {
  std::filesystem::path file;
  std::string clip_name;  // path relative to the folder given, without ".npz" ('/' kept); a file given: its stem
};

// Files (any name) and folders (searched recursively for *.npz, any case, sorted by relative path).
// Throws Error(missing_input) for a missing input or a folder without .npz files, Error(bad_data) when
// two files would get the same clip name. Inside folders, AMASS's per-subject "shape.npz" files (betas and
// gender, no motion) are not clips: they are left out and listed in *shape_files.
std::vector<SmplSource> collect_smpl_sources(const std::vector<std::filesystem::path>& inputs,
                                             std::vector<std::string>* shape_files = nullptr);

struct SmplImportOptions {
  std::optional<SmplLayout> layout;            // nullopt: detected from the keys
  double fps = 0.0;                            // > 0: overrides the file's (AIST++ has none: 60)
  const SmplBodyModel* body_model = nullptr;   // per-clip offsets from betas; else the mean shape
};

struct SmplClipInfo {
  SmplLayout layout = SmplLayout::smplh;
  std::int64_t frames = 0;
  float fps = 0.0f;
  std::vector<float> offsets;  // [24*3] with a body model, else empty
};

// Checks keys, dtypes and shapes (pose widths, frame counts), the frame rate and AIST++'s scaling.
// Throws Error(bad_data) naming the file and key.
SmplClipInfo scan_smpl_file(const NpzReader& npz, const SmplImportOptions& options);

struct SmplClipData {
  std::vector<NpzEntry> arrays;          // every member, in order
  std::vector<float> local_rotation;     // [frames*24*4] (w, x, y, z)
  std::vector<float> root_translation;   // [frames*3] meters
};

// Reads the whole file; throws Error(bad_data) naming the file, key, frame and column of a NaN or
// infinite pose or translation.
SmplClipData read_smpl_file(const NpzReader& npz, const SmplClipInfo& info, const SmplImportOptions& options);
// The same into `out`, reusing the capacity of its buffers (a clip recycled by the import pipeline):
// after the first few clips, reading allocates and page-faults nothing.
void read_smpl_file(const NpzReader& npz, const SmplClipInfo& info, const SmplImportOptions& options, SmplClipData& out);

// The quaternions import makes of one clip's pose arrays (the same as read_smpl_file's): export
// compares them with the file's to find the joints a repair changed.
void smpl_poses_to_quats(const std::vector<const NpzEntry*>& pose_arrays, SmplLayout layout, std::int64_t frames,
                         std::vector<float>& local_rotation);

}  // namespace declash::io
