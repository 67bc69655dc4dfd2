#pragma once
// Joint-angle motion files of one robot (io/robot/joint_csv.hpp, io/robot/qpos_npz.hpp) in and out of a
// dataset: import reads every file into one MotionData (the model's skeleton, one clip per file) with
// /frames/joint_position filled and their source layout kept (io/robot/robot_source.hpp, /source/npz);
// export writes a clip back in its layout, the kept text or bits for every frame a repair left alone.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/pipeline/memory_frames.hpp"
#include "io/npz_writer.hpp"
#include "io/robot/joint_motion.hpp"
#include "io/robot/robot_model.hpp"
#include "io/robot/robot_source.hpp"

namespace declash::io {

enum class RobotMotionFormat : std::uint8_t { csv, npz };
const char* robot_motion_format_name(RobotMotionFormat format);

struct RobotMotionFile {
  std::filesystem::path file;
  std::string clip_name;  // path relative to the folder given, without its extension; a file given: its stem
  RobotMotionFormat format = RobotMotionFormat::csv;
};

// Files (any name: the format from --format, else the extension .csv / .npz) and folders (searched
// recursively for the format's extension, or both, sorted by relative path). Throws Error(missing_input)
// for a missing input or a folder without motion files, Error(bad_data) for a file of unknown format or
// two files with one clip name.
std::vector<RobotMotionFile> collect_robot_motion(const std::vector<std::filesystem::path>& inputs,
                                                  std::optional<RobotMotionFormat> format);

struct RobotImport {
  engine::MotionData data;
  RobotSourceSet source;
  std::vector<std::vector<NpzEntry>> npz_arrays;  // [K] a .npz clip's arrays, empty for CSV clips
};

// Reads every file against the model. fps > 0 sets every clip's rate (a .npz's own `fps` otherwise,
// else 30). Throws Error(bad_data) naming the file, line (or frame) and column of bad values.
RobotImport import_robot_motion(const RobotModel& model, const std::vector<RobotMotionFile>& files, double fps);

struct RobotExportFacts {
  std::int64_t frames_verbatim = 0;   // every value as the source had it
  std::int64_t frames_rewritten = 0;  // some value changed
};

// One clip back in `format` (a CSV file's text, or a .npz's arrays). `frames` holds the clip's frames.
// A clip exported in the layout it was imported from keeps its source rows / arrays for unchanged frames;
// in the other layout every value is written afresh (CSV from .npz: shortest decimals; .npz from CSV:
// qpos float64 and fps). Throws Error(bad_data) when the dataset does not fit its source layout.
std::string export_robot_csv(const engine::MotionHeader& header, const RobotSourceSet& source,
                             const std::vector<NpzEntry>* npz_arrays, std::size_t clip, const engine::FrameBlock& frames,
                             RobotExportFacts* facts);
std::vector<NpzEntry> export_robot_npz(const engine::MotionHeader& header, const RobotSourceSet& source,
                                       const std::vector<NpzEntry>* npz_arrays, std::size_t clip,
                                       const engine::FrameBlock& frames, RobotExportFacts* facts);

}  // namespace declash::io
