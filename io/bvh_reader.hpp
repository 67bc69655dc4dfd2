#pragma once
// BVH (Biovision hierarchy) files: parsing one file's text into its joints, channels and values
// (BvhDocument), and converting that into one clip for the engine (BvhClip): local unit quaternions
// (w, x, y, z) per joint and frame, a root translation per frame, and bone offsets in meters.
//
// Conventions, as Blender and the LAFAN1 loader read BVH:
// - rotations compose in the order the channels are listed ("Zrotation Xrotation Yrotation" gives
//   R = Rz * Rx * Ry), angles in degrees; the file's axes are kept as they are;
// - position channels replace the joint's OFFSET (an axis without a channel reads 0);
// - every End Site becomes a leaf joint named "<parent>_end" with identity rotation;
// - a non-root joint whose position channels move while everything above it is static (Bandai
//   Namco's Hips under joint_Root) becomes the stored root, the static ancestors' transform folded
//   into its per-frame rotation and translation; any other moving position channel is refused.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "engine/skeleton.hpp"
#include "io/euler.hpp"
#include "io/unit.hpp"

namespace declash::io {

enum class BvhChannel : std::uint8_t { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

// One ROOT, JOINT or End Site as written in the file.
struct BvhJoint {
  std::string name;            // as written; End Sites get "<parent>_end" (made unique if taken)
  std::int32_t parent = -1;    // index into BvhDocument::joints, -1 for the root
  bool end_site = false;
  int line = 0;                // 1-based line of its ROOT / JOINT / End Site keyword
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // file units
  std::vector<BvhChannel> channels;  // in file order; empty for End Sites
  int first_column = 0;        // column of channels[0] in a frame's values
};

// The parsed file, before any interpretation. Joints are in file order (parents first).
struct BvhDocument {
  std::string source;              // file name used in messages
  std::vector<BvhJoint> joints;
  int num_channels = 0;            // values per frame, sum of all CHANNELS counts (> 0)
  double frame_time = 0.0;         // seconds, finite and > 0
  std::int64_t num_frames = 0;     // frames present (equal to the "Frames:" line, checked)
  std::vector<double> values;      // [num_frames][num_channels], file units and degrees
  int first_frame_line = 0;        // line of the first frame's values
  std::size_t motion_offset = 0;   // byte offset of the MOTION keyword: the hierarchy is the text before it
  std::size_t values_offset = 0;   // byte offset just past the "Frame Time:" line: the frame lines follow
};

// The file's own text, kept so an export can restore the layout exactly (io/bvh_source.hpp):
// hierarchy + motion_header + frame_text is the file again, less blank lines (and with a last '\n').
struct BvhSourceText {
  std::string hierarchy;      // from the start (a byte order mark included) up to MOTION
  std::string motion_header;  // "MOTION" through the "Frame Time:" line and its line end
  std::string frame_text;     // each frame's line as written (a '\r' kept), each ended by '\n'
};

// Cuts a parsed file's text into its BvhSourceText (the lines with at least one value are the frames).
BvhSourceText source_text(std::string_view text, const BvhDocument& doc);

// Parses BVH text (CRLF or LF, optional UTF-8 BOM, tabs or spaces). Throws io::Error(bad_data) naming
// source, the line and what was expected: missing MOTION, unbalanced braces, bad channel counts or
// names, non-numeric or non-finite values, wrong values per line, Frames count mismatch, Frame Time
// <= 0. Iterative (any depth), and allocates only as lines arrive, never from the Frames count.
BvhDocument parse_bvh(std::string_view text, const std::string& source);

// One clip in the engine's terms.
struct BvhClip {
  std::string source;
  engine::SkeletonSpec skeleton;        // meters; joint_offset[0..2] is the rest root offset
  float fps = 0.0f;                     // 1 / Frame Time, rounded to an integer within 1e-4 relative
  std::int64_t num_frames = 0;
  std::vector<float> local_rotation;    // [num_frames][J][4] (w, x, y, z), unit
  std::vector<float> root_translation;  // [num_frames][3] meters
  std::string promoted_root;            // joint made the stored root, or empty
  std::vector<std::string> dropped_joints;  // the static ancestors folded into it
  double height = 0.0;                  // largest extent of the first frame's joint positions, meters
  // how the stored root relates to the file's joints (for writing frames back in the file's layout)
  std::size_t first_joint = 0;          // file joint that is stored joint 0 (> 0 after a promotion)
  Eigen::Quaterniond folded_rotation = Eigen::Quaterniond::Identity();  // the dropped ancestors' transform,
  Eigen::Vector3d folded_translation = Eigen::Vector3d::Zero();         // file units
  BvhSourceText text;                   // filled by read_bvh only
};

// Plausible body heights for the unit warning, meters.
inline constexpr double kMinPlausibleHeight = 0.6;
inline constexpr double kMaxPlausibleHeight = 3.0;

// Interprets a parsed file with the given unit. Throws io::Error(bad_data) when a moving position
// channel cannot be represented, or names repeat. Appends warnings (promotion, implausible height,
// each prefixed with the source) to *warnings when given.
BvhClip convert_bvh(const BvhDocument& doc, const LengthUnit& unit, std::vector<std::string>* warnings = nullptr);

// Reads and converts one file. Throws io::Error(missing_input) when it cannot be read.
BvhClip read_bvh(const std::filesystem::path& file, const LengthUnit& unit,
                 std::vector<std::string>* warnings = nullptr);

// The file's bytes. Throws io::Error(missing_input) naming the file when it cannot be read.
std::string read_text_file(const std::filesystem::path& file);

// Warning texts, without the source prefix; empty when there is nothing to say.
std::string promotion_warning(const BvhClip& clip);
std::string height_warning(const BvhClip& clip, const LengthUnit& unit);

}  // namespace declash::io
