#include "io/bvh_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <system_error>

#include "io/error.hpp"

namespace declash::io {
namespace {

// parsing: a cursor over the text that hands out whitespace-separated tokens with their line, and
// whole lines for the MOTION section; nothing recursive, so any hierarchy depth parses

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  throw Error(ErrorKind::bad_data, source + ":" + std::to_string(line) + ": " + what);
}

// a token for messages, cut short so a binary file does not produce a megabyte of error text
std::string quoted(std::string_view token) {
  constexpr std::size_t kMax = 40;
  if (token.size() > kMax) return "'" + std::string(token.substr(0, kMax)) + "...'";
  return "'" + std::string(token) + "'";
}

bool parse_number(std::string_view s, double& value) {
  // from_chars takes no leading '+', which some exporters write
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

class Cursor {
 public:
  explicit Cursor(std::string_view text) : text_(text) {
    // a UTF-8 byte order mark is not part of the first keyword
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  }

  int line() const { return line_; }
  std::size_t position() const { return pos_; }

  // next token, crossing line ends; false at the end of the text
  bool next(std::string_view& token, int& token_line) {
    while (pos_ < text_.size() && (is_space(text_[pos_]) || text_[pos_] == '\n')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= text_.size()) return false;
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '\n') ++pos_;
    token = text_.substr(begin, pos_ - begin);
    token_line = line_;
    return true;
  }

  // the rest of the current line, trimmed; the cursor moves to its end
  std::string_view rest_of_line() {
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view rest = text_.substr(begin, pos_ - begin);
    while (!rest.empty() && is_space(rest.front())) rest.remove_prefix(1);
    while (!rest.empty() && is_space(rest.back())) rest.remove_suffix(1);
    return rest;
  }

  // the rest of the current line (all of the next one after a previous call) and its number;
  // false at the end of the text
  bool next_line(std::string_view& out, int& out_line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    out = text_.substr(begin, pos_ - begin);
    out_line = line_;
    if (pos_ < text_.size()) {
      ++pos_;  // past '\n'
      ++line_;
    }
    return true;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

bool parse_channel(std::string_view name, BvhChannel& channel) {
  static constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                                "Xrotation", "Yrotation", "Zrotation"};
  for (std::size_t k = 0; k < std::size(kNames); ++k) {
    const std::string_view want = kNames[k];
    const bool same = name.size() == want.size() &&
                      std::equal(name.begin(), name.end(), want.begin(), [](char a, char b) {
                        return (a | 0x20) == (b | 0x20);  // ASCII letters, case-insensitive
                      });
    if (same) {
      channel = static_cast<BvhChannel>(k);
      return true;
    }
  }
  return false;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// the value after "Frames:" or "Frame Time:" on a header line of the MOTION section
std::string_view after_label(std::string_view line, std::string_view first, std::string_view second) {
  line = trim(line);
  if (line.substr(0, first.size()) != first) return {};
  line.remove_prefix(first.size());
  if (!second.empty()) {
    line = trim(line);
    if (line.substr(0, second.size()) != second) return {};
    line.remove_prefix(second.size());
  }
  return trim(line);
}

class HierarchyParser {
 public:
  HierarchyParser(Cursor& cursor, BvhDocument& doc) : cursor_(cursor), doc_(doc) {}

  void run() {
    std::string_view token;
    int line = 0;
    if (!cursor_.next(token, line)) fail(doc_.source, cursor_.line(), "the file is empty: expected HIERARCHY");
    if (token != "HIERARCHY") fail(doc_.source, line, "expected HIERARCHY, got " + quoted(token));
    if (!cursor_.next(token, line) || token != "ROOT")
      fail(doc_.source, line, "expected ROOT after HIERARCHY" + got(token));
    open_joint(line, false);
    // one loop over tokens with an explicit stack of open joints
    while (!open_.empty()) {
      if (!cursor_.next(token, line)) {
        const BvhJoint& j = doc_.joints[open_.back()];
        fail(doc_.source, cursor_.line(), "unexpected end of file: expected '}' closing '" + j.name +
                                              "' (opened on line " + std::to_string(j.line) + ")");
      }
      if (token == "OFFSET") read_offset(line);
      else if (token == "CHANNELS") read_channels(line);
      else if (token == "JOINT") child(line, false);
      else if (token == "End") {
        std::string_view site;
        int site_line = 0;
        if (!cursor_.next(site, site_line) || site != "Site" || site_line != line)
          fail(doc_.source, line, "expected 'End Site'" + got(site));
        child(line, true);
      } else if (token == "}") close_joint(line);
      else if (token == "MOTION") {
        fail(doc_.source, line, "unbalanced braces: MOTION while '" + doc_.joints[open_.back()].name +
                                    "' (line " + std::to_string(doc_.joints[open_.back()].line) + ") is still open");
      } else {
        fail(doc_.source, line, "expected OFFSET, CHANNELS, JOINT, End Site or '}', got " + quoted(token));
      }
    }
    if (!cursor_.next(token, line)) fail(doc_.source, cursor_.line(), "missing MOTION section after the hierarchy");
    if (token == "}") fail(doc_.source, line, "unbalanced braces: '}' closes no joint");
    if (token == "ROOT") fail(doc_.source, line, "a second ROOT is not supported (one skeleton per file)");
    if (token != "MOTION") fail(doc_.source, line, "expected MOTION after the hierarchy, got " + quoted(token));
    doc_.motion_offset = cursor_.position() - token.size();
    if (!cursor_.rest_of_line().empty()) fail(doc_.source, line, "expected nothing after MOTION on its line");
  }

 private:
  std::string got(std::string_view token) const { return token.empty() ? "" : ", got " + quoted(token); }

  void open_joint(int line, bool end_site) {
    BvhJoint joint;
    joint.line = line;
    joint.end_site = end_site;
    joint.parent = open_.empty() ? -1 : open_.back();
    bool brace = false;
    if (!end_site) {
      // names are kept as written, spaces included; "JOINT name {" on one line is accepted
      std::string_view name = cursor_.rest_of_line();
      if (!name.empty() && name.back() == '{') {
        brace = true;
        name = trim(name.substr(0, name.size() - 1));
      }
      if (name.empty()) fail(doc_.source, line, "expected a joint name after ROOT or JOINT");
      joint.name = std::string(name);
    }
    if (!brace) {
      std::string_view token;
      int brace_line = 0;
      if (!cursor_.next(token, brace_line) || token != "{")
        fail(doc_.source, brace_line, "expected '{' after " + (end_site ? std::string("End Site") : "'" + joint.name + "'") +
                                          got(token));
    }
    open_.push_back(static_cast<std::int32_t>(doc_.joints.size()));
    has_offset_.push_back(false);
    has_channels_.push_back(false);
    doc_.joints.push_back(std::move(joint));
  }

  void child(int line, bool end_site) {
    if (doc_.joints[open_.back()].end_site)
      fail(doc_.source, line, "an End Site cannot have children: expected OFFSET or '}'");
    open_joint(line, end_site);
  }

  void close_joint(int line) {
    const std::int32_t j = open_.back();
    if (!has_offset_[j]) fail(doc_.source, line, "'" + label(j) + "' has no OFFSET: expected OFFSET x y z");
    open_.pop_back();
  }

  std::string label(std::int32_t j) const {
    const BvhJoint& joint = doc_.joints[j];
    return joint.end_site ? "End Site of " + doc_.joints[joint.parent].name : joint.name;
  }

  void read_offset(int line) {
    const std::int32_t j = open_.back();
    if (has_offset_[j]) fail(doc_.source, line, "'" + label(j) + "' has a second OFFSET");
    for (int k = 0; k < 3; ++k) {
      std::string_view token;
      int value_line = 0;
      double value = 0.0;
      if (!cursor_.next(token, value_line) || !parse_number(token, value))
        fail(doc_.source, value_line, "expected 3 OFFSET numbers, got " + (token.empty() ? "end of file" : quoted(token)));
      if (!std::isfinite(value)) fail(doc_.source, value_line, "OFFSET value " + quoted(token) + " is not finite");
      doc_.joints[j].offset[k] = value;
    }
    has_offset_[j] = true;
  }

  void read_channels(int line) {
    const std::int32_t j = open_.back();
    BvhJoint& joint = doc_.joints[j];
    if (joint.end_site) fail(doc_.source, line, "an End Site has no CHANNELS: expected OFFSET or '}'");
    if (has_channels_[j]) fail(doc_.source, line, "'" + joint.name + "' has a second CHANNELS line");
    std::string_view token;
    int count_line = 0;
    double count = 0.0;
    if (!cursor_.next(token, count_line) || !parse_number(token, count) || count != std::floor(count) || count < 0 ||
        count > 6)
      fail(doc_.source, count_line, "expected a channel count from 0 to 6 after CHANNELS, got " + quoted(token));
    const int n = static_cast<int>(count);
    unsigned seen = 0;
    for (int k = 0; k < n; ++k) {
      BvhChannel channel{};
      int name_line = 0;
      const bool found = cursor_.next(token, name_line) && name_line == line;
      if (!found || !parse_channel(token, channel))
        fail(doc_.source, line,
             "CHANNELS " + std::to_string(n) + " of '" + joint.name + "': expected channel name " + std::to_string(k + 1) +
                 " (Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation), got " +
                 (found ? quoted(token) : std::string("the end of the line")));
      const unsigned bit = 1u << static_cast<unsigned>(channel);
      if (seen & bit) fail(doc_.source, line, "'" + joint.name + "' lists channel " + quoted(token) + " twice");
      seen |= bit;
      joint.channels.push_back(channel);
    }
    if (!cursor_.rest_of_line().empty())
      fail(doc_.source, line, "'" + joint.name + "': more channel names than CHANNELS " + std::to_string(n));
    joint.first_column = doc_.num_channels;
    doc_.num_channels += n;
    has_channels_[j] = true;
  }

  Cursor& cursor_;
  BvhDocument& doc_;
  std::vector<std::int32_t> open_;  // stack of open joints, innermost last
  std::vector<bool> has_offset_;    // [joints]
  std::vector<bool> has_channels_;  // [joints]
};

// End Sites are named "<parent>_end", with a number appended if a joint already has that name
void name_end_sites(BvhDocument& doc) {
  std::set<std::string> taken;
  for (const BvhJoint& j : doc.joints)
    if (!j.end_site) taken.insert(j.name);
  for (BvhJoint& j : doc.joints) {
    if (!j.end_site) continue;
    const std::string base = doc.joints[j.parent].name + "_end";
    std::string name = base;
    for (int k = 2; taken.count(name) != 0; ++k) name = base + std::to_string(k);
    taken.insert(name);
    j.name = name;
  }
}

void parse_motion(Cursor& cursor, BvhDocument& doc) {
  std::string_view line;
  int number = cursor.line();
  // the two header lines, skipping blank lines
  auto header_line = [&](const char* what) {
    while (cursor.next_line(line, number))
      if (!trim(line).empty()) return;
    fail(doc.source, number, std::string("unexpected end of file: expected '") + what + "'");
  };
  header_line("Frames: N");
  const std::string_view frames_text = after_label(line, "Frames:", "");
  std::int64_t declared = -1;
  {
    const auto [end, ec] = std::from_chars(frames_text.data(), frames_text.data() + frames_text.size(), declared);
    if (frames_text.empty() || ec != std::errc() || end != frames_text.data() + frames_text.size() || declared < 0)
      fail(doc.source, number, "expected 'Frames: N' with N a non-negative integer, got " + quoted(trim(line)));
  }
  header_line("Frame Time: seconds");
  doc.values_offset = cursor.position();
  const std::string_view time_text = after_label(line, "Frame", "Time:");
  if (time_text.empty() || !parse_number(time_text, doc.frame_time))
    fail(doc.source, number, "expected 'Frame Time: seconds', got " + quoted(trim(line)));
  if (!std::isfinite(doc.frame_time) || doc.frame_time <= 0.0)
    fail(doc.source, number, "Frame Time must be a finite number of seconds > 0, got " + quoted(time_text));

  // one frame per line; the values grow as lines arrive, and the count is compared at the end
  const std::size_t columns = static_cast<std::size_t>(doc.num_channels);
  while (cursor.next_line(line, number)) {
    std::size_t pos = 0;
    std::size_t count = 0;
    while (true) {
      while (pos < line.size() && is_space(line[pos])) ++pos;
      if (pos >= line.size()) break;
      const std::size_t begin = pos;
      while (pos < line.size() && !is_space(line[pos])) ++pos;
      const std::string_view token = line.substr(begin, pos - begin);
      if (count == columns)
        fail(doc.source, number, "frame " + std::to_string(doc.num_frames + 1) + " has more than " +
                                            std::to_string(columns) + " values (the hierarchy's channel count)");
      double value = 0.0;
      if (!parse_number(token, value))
        fail(doc.source, number, "value " + std::to_string(count + 1) + " of frame " +
                                            std::to_string(doc.num_frames + 1) + ": expected a number, got " + quoted(token));
      if (!std::isfinite(value))
        fail(doc.source, number, "value " + std::to_string(count + 1) + " of frame " +
                                            std::to_string(doc.num_frames + 1) + " is not finite: " + quoted(token));
      doc.values.push_back(value);
      ++count;
    }
    if (count == 0) continue;  // blank lines (often the last) carry no frame
    if (count != columns)
      fail(doc.source, number, "frame " + std::to_string(doc.num_frames + 1) + " has " + std::to_string(count) +
                                          " values, expected " + std::to_string(columns) + " (the hierarchy's channel count)");
    if (doc.num_frames == 0) doc.first_frame_line = number;
    ++doc.num_frames;
    if (doc.num_frames > declared)
      fail(doc.source, number, "more frame lines than 'Frames: " + std::to_string(declared) + "'");
  }
  if (doc.num_frames != declared)
    fail(doc.source, number, "'Frames: " + std::to_string(declared) + "' but the file holds " +
                                        std::to_string(doc.num_frames) + " frame lines");
}

// conversion: from columns of the file to the engine's skeleton and frames

// channel values that vary less than this over the clip count as constant
constexpr double kStaticPosition = 1e-6;  // meters
constexpr double kStaticRotation = 1e-6;  // degrees

struct JointColumns {
  int position[3] = {-1, -1, -1};  // column of X/Y/Z position, -1 where absent
  bool has_position = false;
  std::vector<Axis> rotation_axis;
  std::vector<int> rotation_column;
};

std::vector<JointColumns> joint_columns(const BvhDocument& doc) {
  std::vector<JointColumns> out(doc.joints.size());
  for (std::size_t j = 0; j < doc.joints.size(); ++j) {
    const BvhJoint& joint = doc.joints[j];
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      const int column = joint.first_column + static_cast<int>(k);
      const int c = static_cast<int>(joint.channels[k]);
      if (c < 3) {
        out[j].position[c] = column;
        out[j].has_position = true;
      } else {
        out[j].rotation_axis.push_back(static_cast<Axis>(c - 3));
        out[j].rotation_column.push_back(column);
      }
    }
  }
  return out;
}

double column_range(const BvhDocument& doc, int column) {
  if (doc.num_frames == 0) return 0.0;
  const std::size_t stride = static_cast<std::size_t>(doc.num_channels);
  double lo = doc.values[static_cast<std::size_t>(column)];
  double hi = lo;
  for (std::int64_t f = 1; f < doc.num_frames; ++f) {
    const double v = doc.values[static_cast<std::size_t>(f) * stride + static_cast<std::size_t>(column)];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return hi - lo;
}

// file units; an axis without a channel reads 0, as Blender reads it
Eigen::Vector3d position_at(const BvhDocument& doc, const JointColumns& c, std::int64_t f) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  const double* row = doc.values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(doc.num_channels);
  for (int k = 0; k < 3; ++k)
    if (c.position[k] >= 0) p[k] = row[c.position[k]];
  return p;
}

Eigen::Quaterniond rotation_at(const BvhDocument& doc, const JointColumns& c, std::int64_t f) {
  double degrees[3] = {0.0, 0.0, 0.0};
  const double* row = doc.values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(doc.num_channels);
  for (std::size_t k = 0; k < c.rotation_column.size(); ++k) degrees[k] = row[c.rotation_column[k]];
  return compose_euler_degrees(c.rotation_axis.data(), degrees, c.rotation_axis.size());
}

// the joint's local translation in frame f: position channels replace the OFFSET
Eigen::Vector3d translation_at(const BvhDocument& doc, const std::vector<JointColumns>& cols, std::size_t j,
                               std::int64_t f) {
  return cols[j].has_position ? position_at(doc, cols[j], f) : doc.joints[j].offset;
}

// the lowest non-root joint whose position channels move, or -1; refuses what cannot be represented
int find_promoted_root(const BvhDocument& doc, const std::vector<JointColumns>& cols, double meters_per_unit) {
  const std::size_t n = doc.joints.size();
  std::vector<bool> moves(n, false), is_static(n, true);
  std::vector<int> children(n, 0);
  for (std::size_t j = 0; j < n; ++j) {
    for (int k = 0; k < 3; ++k)
      if (cols[j].position[k] >= 0 && column_range(doc, cols[j].position[k]) * meters_per_unit > kStaticPosition)
        moves[j] = true;
    bool turns = false;
    for (int column : cols[j].rotation_column) turns = turns || column_range(doc, column) > kStaticRotation;
    is_static[j] = !moves[j] && !turns;
    if (doc.joints[j].parent >= 0) ++children[static_cast<std::size_t>(doc.joints[j].parent)];
  }
  int mover = -1;
  for (std::size_t j = 1; j < n; ++j) {
    if (!moves[j]) continue;
    const BvhJoint& joint = doc.joints[j];
    auto refuse = [&](const std::string& why) {
      fail(doc.source, joint.line, "the position channels of '" + joint.name + "' change over time, but " + why +
                                       ", so fixed bone offsets cannot represent it");
    };
    if (mover >= 0) refuse("'" + doc.joints[static_cast<std::size_t>(mover)].name + "' above it moves too");
    // everything above must be a static chain with no other branch hanging off it
    for (std::int32_t a = joint.parent; a >= 0; a = doc.joints[static_cast<std::size_t>(a)].parent) {
      const std::size_t ua = static_cast<std::size_t>(a);
      if (!is_static[ua]) refuse("its ancestor '" + doc.joints[ua].name + "' moves too (it cannot become the root)");
      if (children[ua] != 1)
        refuse("its ancestor '" + doc.joints[ua].name + "' has other children (it cannot become the root)");
    }
    mover = static_cast<int>(j);
  }
  return mover;
}

// fps from Frame Time; 0.0333333 s is meant as 30 fps
float fps_from_frame_time(double frame_time) {
  const double fps = 1.0 / frame_time;
  const double whole = std::round(fps);
  return static_cast<float>(whole > 0.0 && std::abs(fps - whole) <= 1e-4 * fps ? whole : fps);
}

// largest extent of the first frame's joint positions (the rest pose without frames), meters
double pose_extent(const BvhClip& clip) {
  const std::size_t n = clip.skeleton.joint_parent.size();
  std::vector<Eigen::Vector3d> x(n);
  std::vector<Eigen::Quaterniond> r(n);
  const bool posed = clip.num_frames > 0;
  for (std::size_t j = 0; j < n; ++j) {
    const float* q = posed ? &clip.local_rotation[4 * j] : nullptr;
    const Eigen::Quaterniond local = posed ? Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized()
                                           : Eigen::Quaterniond::Identity();
    const float* o = &clip.skeleton.joint_offset[3 * j];
    Eigen::Vector3d t(o[0], o[1], o[2]);
    if (j == 0) {
      if (posed) t = Eigen::Vector3d(clip.root_translation[0], clip.root_translation[1], clip.root_translation[2]);
      x[0] = t;
      r[0] = local;
      continue;
    }
    const std::size_t p = static_cast<std::size_t>(clip.skeleton.joint_parent[j]);
    x[j] = x[p] + r[p] * t;
    r[j] = r[p] * local;
  }
  Eigen::Vector3d lo = x[0], hi = x[0];
  for (const Eigen::Vector3d& v : x) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).maxCoeff();
}

std::string format_meters(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}


}  // namespace

BvhDocument parse_bvh(std::string_view text, const std::string& source) {
  BvhDocument doc;
  doc.source = source;
  Cursor cursor(text);
  HierarchyParser(cursor, doc).run();
  if (doc.num_channels == 0) fail(doc.source, cursor.line(), "the hierarchy declares no channels: nothing moves");
  name_end_sites(doc);
  parse_motion(cursor, doc);
  return doc;
}

std::string read_text_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const std::error_code ec(errno, std::generic_category());
    throw Error(ErrorKind::missing_input, file.string() + ": cannot open: " + ec.message());
  }
  // one read into a string of the file's size (a stream buffer would copy it twice more)
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  std::string text;
  if (size > 0) {
    text.resize(static_cast<std::size_t>(size));
    in.read(text.data(), size);
    text.resize(static_cast<std::size_t>(in.gcount()));
  }
  // a file that grew while being read (or whose size a pipe does not tell) is read to its end
  if (in.good() || size <= 0) {
    in.clear();
    std::ostringstream rest;
    rest << in.rdbuf();
    text += std::move(rest).str();
  }
  if (in.bad()) throw Error(ErrorKind::missing_input, file.string() + ": read failed");
  return text;
}

BvhClip read_bvh(const std::filesystem::path& file, const LengthUnit& unit, std::vector<std::string>* warnings) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw Error(ErrorKind::missing_input, file.string() + ": is a folder, expected a .bvh file");
  const std::string text = read_text_file(file);
  const BvhDocument doc = parse_bvh(text, file.string());
  BvhClip clip = convert_bvh(doc, unit, warnings);
  clip.text = source_text(text, doc);
  return clip;
}

BvhSourceText source_text(std::string_view text, const BvhDocument& doc) {
  BvhSourceText out;
  out.hierarchy = std::string(text.substr(0, doc.motion_offset));
  out.motion_header = std::string(text.substr(doc.motion_offset, doc.values_offset - doc.motion_offset));
  out.frame_text.reserve(text.size() - doc.values_offset + 1);
  std::size_t pos = doc.values_offset;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    // the parser's rule: a line with no token (blank, or only a '\r') carries no frame
    if (!trim(line).empty()) (out.frame_text += line) += '\n';
    pos = end + 1;
  }
  return out;
}


std::string promotion_warning(const BvhClip& clip) {
  if (clip.promoted_root.empty()) return {};
  std::string above;
  for (const std::string& name : clip.dropped_joints) above += (above.empty() ? "'" : ", '") + name + "'";
  return "'" + clip.promoted_root + "' carries the body's translation under static " + above +
         "; made it the stored root, with their fixed transform folded into its rotation and translation (" + above +
         " dropped)";
}

std::string height_warning(const BvhClip& clip, const LengthUnit& unit) {
  if (clip.height >= kMinPlausibleHeight && clip.height <= kMaxPlausibleHeight) return {};
  return "the skeleton is " + format_meters(clip.height) + " m tall with unit '" + unit.name + "' (" +
         format_meters(unit.meters_per_unit) + " m per unit), outside the plausible " +
         format_meters(kMinPlausibleHeight) + "-" + format_meters(kMaxPlausibleHeight) +
         " m: give the file's unit (cm, m, mm, in or meters per unit; CMU's files use about 0.056)";
}

BvhClip convert_bvh(const BvhDocument& doc, const LengthUnit& unit, std::vector<std::string>* warnings) {
  const std::vector<JointColumns> cols = joint_columns(doc);
  const double scale = unit.meters_per_unit;
  const int mover = find_promoted_root(doc, cols, scale);
  // stored joints are the file's from `first` on: all of them, or the promoted joint and its subtree
  // (its ancestors are a single static chain, so they are exactly the joints before it)
  const std::size_t first = mover < 0 ? 0 : static_cast<std::size_t>(mover);
  const std::size_t n = doc.joints.size() - first;

  BvhClip clip;
  clip.source = doc.source;
  clip.num_frames = doc.num_frames;
  clip.fps = fps_from_frame_time(doc.frame_time);
  engine::SkeletonSpec& spec = clip.skeleton;
  std::set<std::string> names;
  for (std::size_t j = first; j < doc.joints.size(); ++j) {
    const BvhJoint& joint = doc.joints[j];
    if (!names.insert(joint.name).second)
      fail(doc.source, joint.line, "joint name '" + joint.name + "' appears twice: names must be unique");
    spec.joint_name.push_back(joint.name);
    spec.joint_parent.push_back(j == first ? -1 : static_cast<std::int32_t>(joint.parent - static_cast<std::int32_t>(first)));
  }
  for (std::size_t j = 0; j < first; ++j) clip.dropped_joints.push_back(doc.joints[j].name);
  if (mover >= 0) clip.promoted_root = doc.joints[first].name;
  clip.first_joint = first;

  // the static ancestors' transform world_from_above (identity without promotion)
  Eigen::Quaterniond above_rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d above_translation = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < first; ++j) {
    above_translation += above_rotation * translation_at(doc, cols, j, 0);
    above_rotation = above_rotation * rotation_at(doc, cols[j], 0);
  }

  clip.folded_rotation = above_rotation;
  clip.folded_translation = above_translation;

  // offsets: constant position channels of non-root joints replace their OFFSET
  spec.joint_offset.resize(3 * n);
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t j = first + s;
    Eigen::Vector3d t = doc.joints[j].offset;
    // a promoted root's folded OFFSET is where the actor stood in the capture volume (-452 cm in
    // Bandai's bow_old), not a body dimension: a root sphere sized from it would swallow the hands, so
    // its rest offset is zero, as CMU's roots are (the per-frame root translation carries the placement)
    if (s == 0) t = mover >= 0 ? Eigen::Vector3d::Zero() : t;
    else if (cols[j].has_position && doc.num_frames > 0) t = position_at(doc, cols[j], 0);
    for (int k = 0; k < 3; ++k) {
      const float meters = static_cast<float>(t[k] * scale);
      if (!std::isfinite(meters))
        fail(doc.source, doc.joints[j].line, "the offset of '" + doc.joints[j].name + "' does not fit float32 meters");
      spec.joint_offset[3 * s + static_cast<std::size_t>(k)] = meters;
    }
  }

  const std::size_t frames = static_cast<std::size_t>(doc.num_frames);
  clip.local_rotation.resize(frames * n * 4);
  clip.root_translation.resize(frames * 3);
  for (std::size_t f = 0; f < frames; ++f) {
    const auto ff = static_cast<std::int64_t>(f);
    for (std::size_t s = 0; s < n; ++s) {
      const std::size_t j = first + s;
      Eigen::Quaterniond q = rotation_at(doc, cols[j], ff);
      if (s == 0) {
        q = (above_rotation * q).normalized();
        if (q.w() < 0.0) q.coeffs() = -q.coeffs();
      }
      float* out = &clip.local_rotation[(f * n + s) * 4];
      out[0] = static_cast<float>(q.w());
      out[1] = static_cast<float>(q.x());
      out[2] = static_cast<float>(q.y());
      out[3] = static_cast<float>(q.z());
    }
    const Eigen::Vector3d root = above_translation + above_rotation * translation_at(doc, cols, first, ff);
    for (int k = 0; k < 3; ++k) {
      const float meters = static_cast<float>(root[k] * scale);
      // finite in the file can still overflow float32 meters (1e300 cm)
      if (!std::isfinite(meters))
        fail(doc.source, doc.first_frame_line + static_cast<int>(f), "the root position does not fit float32 meters");
      clip.root_translation[3 * f + static_cast<std::size_t>(k)] = meters;
    }
  }

  const std::string problem = engine::validate_skeleton(spec);
  if (!problem.empty()) fail(doc.source, 1, "invalid skeleton: " + problem);
  clip.height = pose_extent(clip);
  if (warnings != nullptr) {
    for (const std::string& w : {promotion_warning(clip), height_warning(clip, unit)})
      if (!w.empty()) warnings->push_back(doc.source + ": " + w);
  }
  return clip;
}

}  // namespace declash::io
