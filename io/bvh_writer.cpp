#include "io/bvh_writer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <system_error>

#include "io/error.hpp"
#include "io/euler.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& what) { throw Error(ErrorKind::bad_data, "bvh export: " + what); }

// 9 significant digits, as %.9g, but independent of the C locale
void append_number(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 9);
  out.append(buffer, ec == std::errc() ? end : buffer);
}

struct ClipView {
  const engine::MotionHeader& header;
  const engine::FrameBlock& frames;
  const float* offset;         // [J*3] meters
  std::int64_t start = 0;      // first frame, index into frames
  std::int64_t length = 0;
  int joints = 0;

  const float* rotation(std::int64_t f, int j) const {
    return &frames.local_rotation[(static_cast<std::size_t>(start + f) * static_cast<std::size_t>(joints) +
                                   static_cast<std::size_t>(j)) * 4];
  }
};

// a leaf that the importer would have made from an End Site: its name and a rotation that is identity
bool is_end_site(const ClipView& v, const std::vector<std::vector<int>>& children, int j) {
  const auto& skel = v.header.skeleton;
  if (j == 0 || !children[j].empty() || skel.joint_name[j] != skel.joint_name[skel.joint_parent[j]] + "_end")
    return false;
  for (std::int64_t f = 0; f < v.length; ++f) {
    const float* q = v.rotation(f, j);
    const double x = q[1], y = q[2], z = q[3];
    const double vec = std::sqrt(x * x + y * y + z * z);
    if (!(vec <= 1e-6 * std::abs(double(q[0])))) return false;
  }
  return true;
}

void append_offset(std::string& out, const float* offset, double per_unit) {
  out += "OFFSET";
  for (int k = 0; k < 3; ++k) {
    out += ' ';
    append_number(out, double(offset[k]) * per_unit);
  }
  out += '\n';
}

// indentation is capped, so a chain thousands of joints deep gives a file linear in its length
std::size_t indent_width(int depth) { return static_cast<std::size_t>(std::min(depth, 32)); }

// the hierarchy, depth first with an explicit stack (any depth); returns the joints in channel order
std::vector<int> write_hierarchy(std::string& out, const ClipView& v, double per_unit) {
  const auto& skel = v.header.skeleton;
  std::vector<std::vector<int>> children(static_cast<std::size_t>(v.joints));
  for (int j = 1; j < v.joints; ++j) children[skel.joint_parent[j]].push_back(j);
  std::vector<int> order;
  out += "HIERARCHY\n";
  // entries >= 0 open a joint, entries < 0 close joint ~entry
  std::vector<int> stack{0};
  int depth = 0;
  while (!stack.empty()) {
    const int entry = stack.back();
    stack.pop_back();
    if (entry < 0) {
      --depth;
      out.append(indent_width(depth), '\t');
      out += "}\n";
      continue;
    }
    const int j = entry;
    const std::string indent(indent_width(depth), '\t');
    const std::string inner(indent_width(depth + 1), '\t');
    const float* offset = v.offset + 3 * j;
    if (j != 0 && is_end_site(v, children, j)) {
      out += indent + "End Site\n" + indent + "{\n" + inner;
      append_offset(out, offset, per_unit);
      out += indent + "}\n";
      continue;
    }
    out += indent + (j == 0 ? "ROOT " : "JOINT ") + skel.joint_name[j] + "\n" + indent + "{\n" + inner;
    append_offset(out, offset, per_unit);
    out += inner + (j == 0 ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
                           : "CHANNELS 3 Zrotation Yrotation Xrotation\n");
    order.push_back(j);
    ++depth;
    stack.push_back(~j);
    for (auto it = children[j].rbegin(); it != children[j].rend(); ++it) stack.push_back(*it);
  }
  return order;
}

ClipView checked_view(const engine::MotionHeader& header, std::size_t clip, const engine::FrameBlock& frames) {
  if (const std::string problem = engine::validate_skeleton(header.skeleton); !problem.empty())
    fail("invalid skeleton: " + problem);
  if (clip >= header.clips.size())
    fail("clip " + std::to_string(clip) + " out of range: the header has " + std::to_string(header.clips.size()) + " clips");
  const engine::ClipInfo& info = header.clips[clip];
  const int joints = header.num_joints();
  const std::size_t per_clip = static_cast<std::size_t>(joints) * 3;
  const float* offset = header.skeleton.joint_offset.data();
  if (!header.clip_joint_offset.empty()) {
    if (header.clip_joint_offset.size() != header.clips.size() * per_clip)
      fail("clip_joint_offset holds " + std::to_string(header.clip_joint_offset.size()) + " values, expected K*J*3 = " +
           std::to_string(header.clips.size() * per_clip));
    offset = header.clip_joint_offset.data() + clip * per_clip;
  }
  if (info.length < 0 || info.start < frames.begin || info.start + info.length > frames.begin + frames.count)
    fail("clip '" + info.name + "' spans frames [" + std::to_string(info.start) + ", " +
         std::to_string(info.start + info.length) + ") but the frames given hold [" + std::to_string(frames.begin) +
         ", " + std::to_string(frames.begin + frames.count) + ")");
  const std::size_t count = static_cast<std::size_t>(frames.count);
  if (frames.local_rotation.size() < count * static_cast<std::size_t>(joints) * 4 || frames.root_translation.size() < count * 3)
    fail("the frame block holds fewer values than its " + std::to_string(frames.count) + " frames need");
  if (!std::isfinite(info.fps) || info.fps <= 0.0f)
    fail("clip '" + info.name + "' has fps " + std::to_string(info.fps) + ", expected a finite value > 0");
  for (std::size_t k = 0; k < per_clip; ++k)
    if (!std::isfinite(offset[k])) fail("clip '" + info.name + "': offset of joint " + std::to_string(k / 3) + " is not finite");
  return ClipView{header, frames, offset, info.start - frames.begin, info.length, joints};
}

}  // namespace

void write_bvh(std::ostream& out, const engine::MotionHeader& header, std::size_t clip,
               const engine::FrameBlock& frames, const LengthUnit& unit) {
  const ClipView v = checked_view(header, clip, frames);
  const engine::ClipInfo& info = header.clips[clip];
  const double per_unit = 1.0 / unit.meters_per_unit;
  std::string text;
  const std::vector<int> order = write_hierarchy(text, v, per_unit);
  text += "MOTION\nFrames: " + std::to_string(v.length) + "\nFrame Time: ";
  append_number(text, 1.0 / double(info.fps));
  text += '\n';
  out << text;

  // one line per frame: root position, then (z, y, x) degrees of each joint in hierarchy order
  std::string line;
  for (std::int64_t f = 0; f < v.length; ++f) {
    line.clear();
    const float* root = &frames.root_translation[static_cast<std::size_t>(v.start + f) * 3];
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(root[k])) fail("clip '" + info.name + "' frame " + std::to_string(f) + ": root translation is not finite");
      append_number(line, double(root[k]) * per_unit);
      line += ' ';
    }
    for (const int j : order) {
      const float* q = v.rotation(f, j);
      const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
      const double norm = quat.norm();
      if (!std::isfinite(norm) || norm < 1e-6)
        fail("clip '" + info.name + "' frame " + std::to_string(f) + " joint " + std::to_string(j) + " (" +
             header.skeleton.joint_name[j] + "): quaternion is zero or not finite");
      const Eigen::Vector3d zyx = decompose_zyx_degrees(quat);
      for (int k = 0; k < 3; ++k) {
        append_number(line, zyx[k]);
        line += ' ';
      }
    }
    line.back() = '\n';
    out << line;
  }
}

void write_bvh_file(const fs::path& file, const engine::MotionHeader& header, std::size_t clip,
                    const engine::FrameBlock& frames, const LengthUnit& unit) {
  // a killed export never leaves a half-written file under the final name
  const fs::path temporary = fs::path(file).concat(".tmp");
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(ErrorKind::cannot_create, temporary.string() + ": cannot create");
    try {
      write_bvh(out, header, clip, frames, unit);
    } catch (...) {
      out.close();
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw Error(ErrorKind::write_failed, temporary.string() + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(temporary, file, ec);
  if (ec) throw Error(ErrorKind::write_failed, file.string() + ": cannot rename from " + temporary.string() + ": " + ec.message());
}

std::vector<fs::path> write_bvh_clips(const fs::path& folder, const engine::MotionData& data, const LengthUnit& unit) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw Error(ErrorKind::cannot_create, folder.string() + ": cannot create folder: " + ec.message());
  std::vector<fs::path> files;
  for (std::size_t k = 0; k < data.header.clips.size(); ++k) {
    // a clip name is a file name: no separators, never empty
    std::string name = data.header.clips[k].name;
    for (char& c : name)
      if (c == '/' || c == '\\') c = '_';
    if (name.empty() || name == "." || name == "..") name = "clip_" + std::to_string(k);
    files.push_back(folder / (name + ".bvh"));
    write_bvh_file(files.back(), data.header, k, data.frames, unit);
  }
  return files;
}

}  // namespace declash::io
