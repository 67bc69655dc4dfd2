// declash import robot / declash export robot: joint-angle motion of one robot (the LAFAN1 CSV layout of
// the retargeted Unitree data, MuJoCo qpos in .npz; io/robot/robot_motion.hpp) in and out of the HDF5
// format, against a robot description (--model: URDF or MJCF).

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/number_text.hpp"
#include "cli/output_paths.hpp"
#include "cli/progress.hpp"
#include "cli/robot_model_file.hpp"
#include "engine/pipeline/copy_frames.hpp"
#include "io/atomic_file.hpp"
#include "io/error.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"
#include "io/npz_source.hpp"
#include "io/robot/robot_motion.hpp"

namespace declash::cli {
namespace {

struct RobotImportFlags {
  std::vector<std::string> inputs;
  std::string model;
  std::string output;
  std::string format = "auto";
  double fps = 0.0;
  std::string quat_order = "xyzw";
  std::string compression = "none";
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
};

struct RobotExportFlags {
  std::string input;
  std::string output;
  std::string format = "source";
  std::string clip;
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
};

std::optional<io::RobotMotionFormat> format_flag(const std::string& text) {
  if (text == "csv") return io::RobotMotionFormat::csv;
  if (text == "npz") return io::RobotMotionFormat::npz;
  return std::nullopt;
}

void import_robot(const RobotImportFlags& o) {
  apply_verbosity(o.quiet, o.log_level);
  const auto started = std::chrono::steady_clock::now();
  OutputPaths paths(o.force);
  for (const std::string& input : o.inputs) paths.add_input(input, "an input (a positional argument)");
  paths.add_input(o.model, "--model");
  paths.add_output(o.output, "-o");
  paths.check();
  const io::RobotModel model = load_robot_model(o.model);
  for (const std::string& note : model.notes) spdlog::info("{}: {}", o.model, note);
  const std::vector<io::RobotMotionFile> files =
      io::collect_robot_motion(std::vector<std::filesystem::path>(o.inputs.begin(), o.inputs.end()), format_flag(o.format));
  const io::RobotImport imported = io::import_robot_motion(model, files, o.fps);

  io::WriteOptions w;
  w.write_extra = [&imported](io::h5::Id file, io::h5::Id, io::h5::Id, const std::string& path) {
    io::write_robot_source(file, imported.source, path);
    for (std::size_t k = 0; k < imported.npz_arrays.size(); ++k)
      if (imported.source.layout[k] == "npz")
        io::write_npz_source(file, imported.data.header.clips[k].name, "qpos", imported.source.file[k], imported.npz_arrays[k], path);
  };
  w.mode = io::WriteMode::frames;
  w.quat_order = *io::parse_quat_order(o.quat_order);
  w.layout.gzip_level = o.compression == "gzip" ? 4 : -1;
  w.layout.shuffle = o.compression == "gzip";
  w.command = "import robot";
  io::Hdf5Writer writer(o.output, imported.data.header, w);
  Progress progress("import robot", o.quiet);
  engine::MemorySource source(imported.data, w.layout.chunk_frames);
  engine::copy_frames(source, writer, 8 * w.layout.chunk_frames,
                      [&](std::int64_t done, std::int64_t total) { progress.update(done, total); });
  progress.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  spdlog::info("wrote {}: {}, {} frames, {} joints ({} coordinates per frame) in {:.2f} s", o.output,
               count_noun(static_cast<long long>(imported.data.header.clips.size()), "clip"), imported.data.header.num_frames,
               imported.data.header.num_joints(), imported.source.column_coordinate.size(), seconds);
}

void export_robot(const RobotExportFlags& o) {
  apply_verbosity(o.quiet, o.log_level);
  io::preflight_hdf5_input(o.input);
  io::Hdf5Reader reader(o.input);
  const engine::MotionHeader& header = reader.header();
  const std::optional<io::RobotSourceSet> source = io::read_robot_source(o.input, header);
  if (!source)
    throw io::Error(io::ErrorKind::bad_data, o.input + ": has no /source/robot (it was not made by import robot)");
  std::vector<std::size_t> clips;
  for (std::size_t k = 0; k < header.clips.size(); ++k)
    if (o.clip.empty() || header.clips[k].name == o.clip) clips.push_back(k);
  if (clips.empty()) throw CLI::ValidationError("--clip: " + o.input + " has no clip named '" + o.clip + "'");
  const std::vector<std::vector<io::NpzEntry>> arrays = io::read_robot_npz_arrays(o.input, header, *source);
  check_output_folder(o.output);
  const std::filesystem::path out(o.output);
  std::vector<std::string> files;
  std::vector<io::RobotMotionFormat> formats;
  OutputPaths paths(o.force);
  paths.add_input(o.input, "the input file (the positional argument)");
  for (const std::size_t k : clips) {
    const io::RobotMotionFormat f = o.format == "source" ? *format_flag(source->layout[k]) : *format_flag(o.format);
    formats.push_back(f);
    files.push_back((out / (header.clips[k].name + "." + io::robot_motion_format_name(f))).string());
    std::filesystem::create_directories(std::filesystem::path(files.back()).parent_path());
    paths.add_output(files.back(), "-o");
  }
  paths.check();
  Progress progress("export robot", o.quiet);
  engine::FrameBlock frames;
  io::RobotExportFacts facts;
  std::int64_t done = 0, total = 0;
  for (const std::size_t k : clips) total += header.clips[k].length;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const engine::ClipInfo& clip = header.clips[clips[i]];
    reader.read(clip.start, clip.length, frames);
    const std::vector<io::NpzEntry>* kept = source->layout[clips[i]] == "npz" ? &arrays[clips[i]] : nullptr;
    if (formats[i] == io::RobotMotionFormat::csv)
      io::write_file_atomically(files[i], io::export_robot_csv(header, *source, kept, clips[i], frames, &facts));
    else
      io::write_file_atomically(files[i], io::write_npz(io::export_robot_npz(header, *source, kept, clips[i], frames, &facts)));
    done += clip.length;
    progress.update(done, total);
  }
  progress.finish();
  spdlog::info("wrote {} into {}: {} frames as imported, {} with changed joint values",
               count_noun(static_cast<long long>(files.size()), "file"), o.output, facts.frames_verbatim, facts.frames_rewritten);
}

}  // namespace

void add_import_robot_command(CLI::App& import) {
  auto o = std::make_shared<RobotImportFlags>();
  CLI::App* cmd = import.add_subcommand("robot", "Joint-angle motion of a robot (LAFAN1-style CSV, MuJoCo qpos .npz) into one dataset");
  cmd->add_option("inputs", o->inputs, ".csv / .npz files or folders (searched recursively; clip name = path relative to the folder)")
      ->required();
  cmd->add_option("--model", o->model, "Robot description: URDF (.urdf) or MJCF (.xml)")->required();
  cmd->add_option("-o,--output", o->output, "Output HDF5 file")->required();
  cmd->add_option("--format", o->format, "auto (by extension), csv or npz")
      ->check(CLI::IsMember({"auto", "csv", "npz"}))
      ->capture_default_str();
  cmd->add_option("--fps", o->fps, "Frame rate of every clip (default: a .npz's own fps, else 30)")->check(CLI::PositiveNumber);
  cmd->add_option("--quat-order", o->quat_order, "Quaternion order to store")->check(CLI::IsMember({"xyzw", "wxyz"}))->capture_default_str();
  cmd->add_option("--compression", o->compression, "none or gzip")->check(CLI::IsMember({"none", "gzip"}))->capture_default_str();
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force);
  cmd->callback([o] { import_robot(*o); });
}

void add_export_robot_command(CLI::App& exp) {
  auto o = std::make_shared<RobotExportFlags>();
  CLI::App* cmd = exp.add_subcommand("robot", "Clips imported by import robot back as .csv / .npz files into a folder");
  cmd->add_option("input", o->input, "Motion dataset made by import robot, or its repair")->required();
  cmd->add_option("-o,--output", o->output, "Output folder (clip names with '/' make sub-folders)")->required();
  cmd->add_option("--format", o->format, "source (each clip's own layout), csv or npz")
      ->check(CLI::IsMember({"source", "csv", "npz"}))
      ->capture_default_str();
  cmd->add_option("--clip", o->clip, "Only this clip (by name)");
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force);
  cmd->callback([o] { export_robot(*o); });
}

}  // namespace declash::cli
