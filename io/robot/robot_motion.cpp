#include "io/robot/robot_motion.hpp"

#include <algorithm>
#include <cctype>
#include <map>

#include "io/error.hpp"
#include "io/npy_values.hpp"
#include "io/npz_reader.hpp"
#include "io/robot/joint_csv.hpp"
#include "io/robot/qpos_npz.hpp"

namespace declash::io {
namespace fs = std::filesystem;
namespace {

constexpr double kDefaultFps = 30.0;

std::optional<RobotMotionFormat> format_of(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".csv") return RobotMotionFormat::csv;
  if (ext == ".npz") return RobotMotionFormat::npz;
  return std::nullopt;
}

RootQuatOrder order_of(RobotMotionFormat f) { return f == RobotMotionFormat::csv ? RootQuatOrder::xyzw : RootQuatOrder::wxyz; }
RobotMotionFormat layout_format(const std::string& layout) { return layout == "csv" ? RobotMotionFormat::csv : RobotMotionFormat::npz; }

// the row with its root quaternion moved from one order to the other
void reorder_root(double* row, RootQuatOrder from, RootQuatOrder to) {
  if (from == to) return;
  if (from == RootQuatOrder::xyzw) std::rotate(row + 3, row + 6, row + 7);  // x y z w -> w x y z
  else std::rotate(row + 3, row + 4, row + 7);                             // w x y z -> x y z w
}

JointColumns columns_of(const engine::MotionHeader& header, const RobotSourceSet& source, const std::string& where) {
  if (header.skeleton.joint_dof.size() != header.skeleton.joint_parent.size())
    throw Error(ErrorKind::bad_data, where + ": the skeleton has no joint degrees of freedom (/skeleton/dof_type)");
  JointColumns c;
  (void)engine::coordinate_offsets(header.skeleton.joint_dof, &c.coordinates);
  c.coordinate = source.column_coordinate;
  for (std::size_t k = 0; k < c.coordinate.size(); ++k)
    if (c.coordinate[k] >= c.coordinates)
      throw Error(ErrorKind::bad_data, where + ": /source/robot/column_coordinate element " + std::to_string(k) + " is " +
                                           std::to_string(c.coordinate[k]) + ", the skeleton has " + std::to_string(c.coordinates) +
                                           " coordinates");
  return c;
}

// the clip's values as its source holds them ([frames][width], the source's quaternion order)
std::vector<double> source_values(const RobotSourceSet& source, const std::vector<NpzEntry>* npz_arrays, std::size_t clip,
                                  const engine::ClipInfo& info, int width, const std::string& where) {
  if (source.layout[clip] == "csv") {
    if (clip >= source.first_line.size() || source.first_line[clip] + info.length > static_cast<std::int64_t>(source.frame_line.size()))
      throw Error(ErrorKind::bad_data, where + ": /source/robot/frame_text has no rows for clip " + info.name);
    std::string text;
    for (std::int64_t f = 0; f < info.length; ++f) (text += source.frame_line[static_cast<std::size_t>(source.first_line[clip] + f)]) += '\n';
    return parse_joint_csv(text, width - 7, where + ":/source/robot/frame_text (clip " + info.name + ")").values;
  }
  if (npz_arrays == nullptr) throw Error(ErrorKind::bad_data, where + ": clip " + info.name + " has no /source/npz/" + info.name);
  std::vector<NpzEntry> copy = *npz_arrays;
  const NpzEntry* qpos = find_qpos(copy);
  if (qpos == nullptr) throw Error(ErrorKind::bad_data, where + ":/source/npz/" + info.name + ": no qpos");
  std::vector<double> v = qpos_values(*qpos, width, where + ":/source/npz/" + info.name + "/qpos");
  if (qpos->header.shape[0] != info.length)
    throw Error(ErrorKind::bad_data, where + ":/source/npz/" + info.name + "/qpos: " + std::to_string(qpos->header.shape[0]) +
                                         " frames, the clip has " + std::to_string(info.length));
  return v;
}

struct ClipRows {
  std::vector<double> rows;              // [frames][width] in the source's order
  std::vector<std::uint8_t> changed;     // [frames][width]
  std::vector<std::uint8_t> frame_changed;
};

ClipRows clip_rows(const engine::MotionHeader& header, const JointColumns& columns, RootQuatOrder order,
                   const std::vector<double>& source, const engine::ClipInfo& info, const engine::FrameBlock& frames,
                   RobotExportFacts* facts) {
  const int width = columns.width();
  const std::size_t joints = static_cast<std::size_t>(header.num_joints());
  const bool have_positions = !frames.joint_position.empty();
  if (have_positions && frames.joint_position.size() != static_cast<std::size_t>(frames.count * columns.coordinates))
    throw Error(ErrorKind::bad_data, "clip " + info.name + ": /frames/joint_position has " +
                                         std::to_string(frames.joint_position.size() / std::max<std::int64_t>(frames.count, 1)) +
                                         " values per frame, the skeleton " + std::to_string(columns.coordinates));
  ClipRows out;
  out.rows.resize(source.size());
  out.changed.resize(source.size());
  out.frame_changed.resize(static_cast<std::size_t>(info.length));
  std::vector<std::uint8_t> changed;
  for (std::int64_t f = 0; f < info.length; ++f) {
    const std::size_t at = static_cast<std::size_t>(f) * static_cast<std::size_t>(width);
    const bool any = frame_to_row(header.skeleton, columns, order, source.data() + at,
                                  frames.local_rotation.data() + static_cast<std::size_t>(f) * joints * 4,
                                  frames.root_translation.data() + f * 3,
                                  have_positions ? frames.joint_position.data() + f * columns.coordinates : nullptr,
                                  out.rows.data() + at, changed);
    std::copy(changed.begin(), changed.end(), out.changed.begin() + static_cast<std::ptrdiff_t>(at));
    out.frame_changed[static_cast<std::size_t>(f)] = any ? 1 : 0;
    if (facts != nullptr) ++(any ? facts->frames_rewritten : facts->frames_verbatim);
  }
  return out;
}

}  // namespace

const char* robot_motion_format_name(RobotMotionFormat format) { return format == RobotMotionFormat::csv ? "csv" : "npz"; }

std::vector<RobotMotionFile> collect_robot_motion(const std::vector<fs::path>& inputs, std::optional<RobotMotionFormat> format) {
  std::vector<RobotMotionFile> out;
  std::map<std::string, std::string> seen;
  auto add = [&](const fs::path& file, std::string clip, RobotMotionFormat f) {
    const auto [it, fresh] = seen.emplace(clip, file.string());
    if (!fresh)
      throw Error(ErrorKind::bad_data, file.string() + " and " + it->second + " would both be clip '" + clip + "' (rename one)");
    out.push_back({file, std::move(clip), f});
  };
  for (const fs::path& input : inputs) {
    std::error_code error;
    if (fs::is_directory(input, error)) {
      std::vector<std::pair<std::string, fs::path>> found;
      for (auto it = fs::recursive_directory_iterator(input, fs::directory_options::follow_directory_symlink, error);
           !error && it != fs::recursive_directory_iterator(); it.increment(error)) {
        if (!it->is_regular_file(error)) continue;
        const std::optional<RobotMotionFormat> f = format_of(it->path());
        if (!f || (format && *f != *format)) continue;
        fs::path relative = it->path().lexically_relative(input);
        relative.replace_extension();
        found.emplace_back(relative.generic_string(), it->path());
      }
      if (error) throw Error(ErrorKind::missing_input, input.string() + ": cannot list the folder (" + error.message() + ")");
      if (found.empty())
        throw Error(ErrorKind::missing_input, input.string() + ": no " + (format ? std::string(".") + robot_motion_format_name(*format) : std::string(".csv or .npz")) +
                                                  " files in the folder");
      std::sort(found.begin(), found.end());
      for (auto& [clip, file] : found) add(file, clip, *format_of(file));
      continue;
    }
    if (!fs::exists(input, error)) throw Error(ErrorKind::missing_input, input.string() + ": no such file or folder");
    const std::optional<RobotMotionFormat> f = format ? format : format_of(input);
    if (!f) throw Error(ErrorKind::bad_data, input.string() + ": unknown motion format (not .csv or .npz; give --format csv|npz)");
    add(input, input.stem().string(), *f);
  }
  return out;
}

RobotImport import_robot_motion(const RobotModel& model, const std::vector<RobotMotionFile>& files, double fps) {
  if (files.empty()) throw Error(ErrorKind::missing_input, "no motion files to import");
  RobotImport out;
  engine::MotionHeader& header = out.data.header;
  header.skeleton = model.skeleton;
  out.source.model = model.file.string();
  out.source.model_name = model.name;
  const bool any_csv = std::any_of(files.begin(), files.end(), [](const RobotMotionFile& f) { return f.format == RobotMotionFormat::csv; });
  const JointColumns columns = joint_columns(model, any_csv);
  out.source.column_coordinate = columns.coordinate;
  const int width = columns.width();
  const std::size_t joints = model.skeleton.joint_parent.size();
  engine::FrameBlock& frames = out.data.frames;
  for (const RobotMotionFile& file : files) {
    std::vector<double> values;
    engine::ClipInfo clip;
    clip.name = file.clip_name;
    clip.start = header.num_frames;
    out.source.first_line.push_back(static_cast<std::int64_t>(out.source.frame_line.size()));
    if (file.format == RobotMotionFormat::csv) {
      JointCsvText text = read_joint_csv(file.file, width - 7);
      values = std::move(text.values);
      clip.length = text.frames;
      clip.fps = static_cast<float>(fps > 0.0 ? fps : kDefaultFps);
      out.source.frame_line.insert(out.source.frame_line.end(), std::make_move_iterator(text.lines.begin()),
                                   std::make_move_iterator(text.lines.end()));
      out.source.tail.push_back(std::move(text.tail));
      out.npz_arrays.emplace_back();
    } else {
      QposClip q = read_qpos_npz(NpzReader::open_file(file.file.string()), width);
      values = std::move(q.values);
      clip.length = q.frames;
      clip.fps = static_cast<float>(fps > 0.0 ? fps : q.fps > 0.0 ? q.fps : kDefaultFps);
      out.source.tail.emplace_back();
      out.npz_arrays.push_back(std::move(q.arrays));
    }
    out.source.file.push_back(file.file.string());
    out.source.layout.push_back(robot_motion_format_name(file.format));
    const std::size_t first = static_cast<std::size_t>(header.num_frames);
    const std::size_t total = first + static_cast<std::size_t>(clip.length);
    frames.local_rotation.resize(total * joints * 4);
    frames.root_translation.resize(total * 3);
    frames.joint_position.resize(total * static_cast<std::size_t>(columns.coordinates));
    for (std::int64_t f = 0; f < clip.length; ++f) {
      const std::size_t g = first + static_cast<std::size_t>(f);
      const std::string problem = row_to_frame(model.skeleton, columns, order_of(file.format), values.data() + f * width,
                                               frames.local_rotation.data() + g * joints * 4, frames.root_translation.data() + g * 3,
                                               frames.joint_position.data() + g * static_cast<std::size_t>(columns.coordinates));
      if (!problem.empty())
        throw Error(ErrorKind::bad_data, file.file.string() + (file.format == RobotMotionFormat::csv ? ":" + std::to_string(f + 1)
                                                                                                  : ":qpos frame " + std::to_string(f)) +
                                             ": " + problem);
    }
    header.num_frames += clip.length;
    header.clips.push_back(clip);
  }
  frames.begin = 0;
  frames.count = header.num_frames;
  return out;
}

std::string export_robot_csv(const engine::MotionHeader& header, const RobotSourceSet& source, const std::vector<NpzEntry>* npz_arrays,
                             std::size_t clip, const engine::FrameBlock& frames, RobotExportFacts* facts) {
  const engine::ClipInfo& info = header.clips[clip];
  const std::string where = "clip " + info.name;
  const JointColumns columns = columns_of(header, source, where);
  const RobotMotionFormat from = layout_format(source.layout[clip]);
  const int width = columns.width();
  const std::vector<double> values = source_values(source, npz_arrays, clip, info, width, where);
  ClipRows rows = clip_rows(header, columns, order_of(from), values, info, frames, facts);
  std::string text;
  for (std::int64_t f = 0; f < info.length; ++f) {
    const std::size_t at = static_cast<std::size_t>(f) * static_cast<std::size_t>(width);
    if (from == RobotMotionFormat::csv) {
      const std::string& line = source.frame_line[static_cast<std::size_t>(source.first_line[clip] + f)];
      if (rows.frame_changed[static_cast<std::size_t>(f)] == 0) text += line;
      else text += joint_csv_row(line, rows.rows.data() + at, std::vector<std::uint8_t>(rows.changed.begin() + static_cast<std::ptrdiff_t>(at), rows.changed.begin() + static_cast<std::ptrdiff_t>(at) + width), width);
    } else {
      reorder_root(rows.rows.data() + at, RootQuatOrder::wxyz, RootQuatOrder::xyzw);
      text += joint_csv_row({}, rows.rows.data() + at, {}, width);
    }
    text += '\n';
  }
  if (from == RobotMotionFormat::csv) {
    // the source's own ending (no final line end, blank lines)
    text.pop_back();
    text += source.tail[clip];
  }
  return text;
}

std::vector<NpzEntry> export_robot_npz(const engine::MotionHeader& header, const RobotSourceSet& source,
                                       const std::vector<NpzEntry>* npz_arrays, std::size_t clip, const engine::FrameBlock& frames,
                                       RobotExportFacts* facts) {
  const engine::ClipInfo& info = header.clips[clip];
  const std::string where = "clip " + info.name;
  const JointColumns columns = columns_of(header, source, where);
  const RobotMotionFormat from = layout_format(source.layout[clip]);
  const int width = columns.width();
  const std::vector<double> values = source_values(source, npz_arrays, clip, info, width, where);
  ClipRows rows = clip_rows(header, columns, order_of(from), values, info, frames, facts);
  if (from == RobotMotionFormat::npz) {
    std::vector<NpzEntry> arrays = *npz_arrays;
    set_qpos_values(*find_qpos(arrays), rows.rows, rows.changed);
    return arrays;
  }
  // a CSV clip as qpos float64 [T, 7 + n] and its frame rate
  for (std::int64_t f = 0; f < info.length; ++f)
    reorder_root(rows.rows.data() + f * width, RootQuatOrder::xyzw, RootQuatOrder::wxyz);
  NpzEntry qpos;
  qpos.key = "qpos";
  qpos.header.descr = "<f8";
  (void)parse_npy_descr(qpos.header.descr, qpos.header);
  qpos.header.shape = {info.length, width};
  qpos.data.resize(rows.rows.size() * 8);
  for (std::size_t i = 0; i < rows.rows.size(); ++i) npy_set_float(qpos.data, qpos.header, i, rows.rows[i]);
  NpzEntry rate;
  rate.key = "fps";
  rate.header.descr = "<f8";
  (void)parse_npy_descr(rate.header.descr, rate.header);
  rate.data.resize(8);
  npy_set_float(rate.data, rate.header, 0, info.fps);
  return {std::move(qpos), std::move(rate)};
}

}  // namespace declash::io
