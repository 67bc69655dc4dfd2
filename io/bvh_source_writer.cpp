// A clip written back in the layout of the BVH file it came from (io/bvh_source.hpp).

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cstring>
#include <set>

#include "io/bvh_source.hpp"
#include "io/error.hpp"
#include "io/euler.hpp"

namespace declash::io {
namespace {

struct Token {
  std::size_t begin = 0, size = 0;
};

std::vector<Token> tokens_of(std::string_view line) {
  std::vector<Token> out;
  std::size_t pos = 0;
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (pos < line.size()) {
    while (pos < line.size() && space(line[pos])) ++pos;
    if (pos >= line.size()) break;
    const std::size_t begin = pos;
    while (pos < line.size() && !space(line[pos])) ++pos;
    out.push_back({begin, pos - begin});
  }
  return out;
}

double number_of(std::string_view token) {
  if (token.size() > 1 && token[0] == '+') token.remove_prefix(1);
  double value = 0.0;
  std::from_chars(token.data(), token.data() + token.size(), value);
  return value;
}

// value in the style of the token it replaces: as many decimals (at least 4), or 9 significant digits
// when the file wrote it with an exponent
std::string styled(double value, std::string_view like) {
  char buffer[64];
  std::to_chars_result r;
  if (like.find_first_of("eE") != std::string_view::npos) {
    r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 9);
  } else {
    const std::size_t dot = like.find('.');
    const int decimals = dot == std::string_view::npos ? 0 : static_cast<int>(like.size() - dot - 1);
    r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, std::max(decimals, 4));
  }
  return std::string(buffer, r.ec == std::errc() ? r.ptr : buffer);
}

bool same_bits(const float* a, const float* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(float)) == 0; }

}  // namespace

BvhRestoreFacts write_bvh_source_layout(std::ostream& out, const BvhSourceSet& set, const engine::MotionHeader& header,
                                        std::size_t clip, const engine::FrameBlock& frames) {
  const engine::ClipInfo& info = header.clips.at(clip);
  const std::string source = set.file[clip] + " (as kept in /source/bvh)";
  const std::string& hierarchy = set.hierarchy[static_cast<std::size_t>(set.clip_hierarchy[clip])];
  const auto first_line = static_cast<std::size_t>(info.start);
  const auto length = static_cast<std::size_t>(info.length);

  // the original, parsed and converted as the import did: its quaternions are what an untouched frame holds
  std::string text = hierarchy + set.motion_header[clip];
  text.append(std::string_view(set.frame_text).substr(set.line_start[first_line],
                                                      set.line_start[first_line + length] - set.line_start[first_line]));
  const BvhDocument doc = parse_bvh(text, source);
  const BvhClip original = convert_bvh(doc, set.unit);
  const int joints = header.num_joints();
  if (original.skeleton.joint_name != header.skeleton.joint_name ||
      original.skeleton.joint_parent != header.skeleton.joint_parent || original.num_frames != info.length)
    throw Error(ErrorKind::bad_data, source + ": its hierarchy or frame count no longer matches clip '" + info.name +
                                         "' of the file (" + std::to_string(joints) + " joints, " +
                                         std::to_string(info.length) + " frames)");
  if (info.start < frames.begin || info.start + info.length > frames.begin + frames.count)
    throw Error(ErrorKind::bad_data, "bvh export: the frames read do not cover clip '" + info.name + "'");

  out << hierarchy << set.motion_header[clip];
  BvhRestoreFacts facts;
  std::set<std::string> unwritable;
  const std::size_t stored_joints = static_cast<std::size_t>(joints);
  const Eigen::Quaterniond unfold = original.folded_rotation.conjugate();
  for (std::size_t f = 0; f < length; ++f) {
    const std::string_view line = set.frame_line(first_line + f);
    const std::size_t row = static_cast<std::size_t>(info.start - frames.begin) + f;
    const float* now_q = &frames.local_rotation[row * stored_joints * 4];
    const float* was_q = &original.local_rotation[f * stored_joints * 4];
    const float* now_t = &frames.root_translation[row * 3];
    const float* was_t = &original.root_translation[f * 3];
    const bool root_moved = !same_bits(now_t, was_t, 3);
    if (!root_moved && same_bits(now_q, was_q, stored_joints * 4)) {
      out << line << '\n';
      ++facts.frames_verbatim;
      continue;
    }
    ++facts.frames_rewritten;
    const std::vector<Token> tokens = tokens_of(line);
    std::vector<std::string> replaced(tokens.size());
    auto token = [&](int column) { return line.substr(tokens[column].begin, tokens[column].size); };
    for (std::size_t s = 0; s < stored_joints; ++s) {
      const BvhJoint& joint = doc.joints[original.first_joint + s];
      std::vector<int> rotation_columns, position_columns(3, -1);
      std::vector<Axis> axes;
      for (std::size_t c = 0; c < joint.channels.size(); ++c) {
        const int kind = static_cast<int>(joint.channels[c]);
        const int column = joint.first_column + static_cast<int>(c);
        if (kind < 3) position_columns[kind] = column;
        else {
          axes.push_back(static_cast<Axis>(kind - 3));
          rotation_columns.push_back(column);
        }
      }
      if (s == 0 && root_moved) {
        // root = folded_translation + folded_rotation * p, in file units
        const Eigen::Vector3d root(now_t[0], now_t[1], now_t[2]);
        const Eigen::Vector3d p = unfold * (root / set.unit.meters_per_unit - original.folded_translation);
        for (int k = 0; k < 3; ++k) {
          if (position_columns[k] >= 0) replaced[position_columns[k]] = styled(p[k], token(position_columns[k]));
          else if (now_t[k] != was_t[k]) unwritable.insert(joint.name + " (its translation)");
        }
      }
      if (same_bits(now_q + 4 * s, was_q + 4 * s, 4)) continue;
      Eigen::Quaterniond q(now_q[4 * s], now_q[4 * s + 1], now_q[4 * s + 2], now_q[4 * s + 3]);
      if (s == 0) q = unfold * q;  // the stored root holds the dropped ancestors' rotation folded in
      const bool three_axes = axes.size() == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
      if (!three_axes) {
        // a rotation that moved a joint without three rotation channels cannot be written; a leaf's
        // (an End Site's) rotation moves nothing, so its change is no loss
        if (!joint.end_site) unwritable.insert(joint.name);
        continue;
      }
      const Eigen::Vector3d near(number_of(token(rotation_columns[0])), number_of(token(rotation_columns[1])),
                                 number_of(token(rotation_columns[2])));
      const Eigen::Vector3d degrees = decompose_euler_degrees(q, axes.data(), near);
      for (int k = 0; k < 3; ++k) replaced[rotation_columns[k]] = styled(degrees[k], token(rotation_columns[k]));
    }
    // the line with the new values in place of the old, separators as written
    std::string rewritten;
    std::size_t pos = 0;
    for (std::size_t t = 0; t < tokens.size(); ++t) {
      rewritten.append(line, pos, tokens[t].begin - pos);
      if (replaced[t].empty()) rewritten.append(line, tokens[t].begin, tokens[t].size);
      else rewritten += replaced[t];
      pos = tokens[t].begin + tokens[t].size;
    }
    rewritten.append(line, pos, std::string::npos);
    out << rewritten << '\n';
  }
  facts.unwritable_joints.assign(unwritable.begin(), unwritable.end());
  return facts;
}

}  // namespace declash::io
