// declash import bvh / declash export bvh: BVH files in and out of the HDF5 format.

#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/output_paths.hpp"
#include "engine/pipeline/copy_frames.hpp"
#include "engine/pipeline/memory_frames.hpp"
#include "io/bvh_import.hpp"
#include "io/bvh_writer.hpp"
#include "io/atomic_file.hpp"
#include "io/error.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"

namespace declash::cli {
namespace {

struct ImportOptions {
  std::vector<std::string> inputs;
  std::string output;
  std::string unit = "cm";
  std::string quat_order = "xyzw";
  std::string compression = "none";
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
};

struct ExportOptions {
  std::string input;
  std::string output;
  std::string clip;
  std::string unit = "cm";
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
};

io::LengthUnit unit_or_usage_error(const std::string& text) {
  const std::optional<io::LengthUnit> unit = io::parse_length_unit(text);
  if (!unit) throw CLI::ValidationError("--unit", "expected cm, m, mm, in or a positive factor, got " + text);
  return *unit;
}

void import_bvh(const ImportOptions& o) {
  apply_verbosity(o.quiet, o.log_level);
  const io::LengthUnit unit = unit_or_usage_error(o.unit);
  OutputPaths paths(o.force);
  for (const std::string& input : o.inputs) paths.add_input(input, "an input (a positional argument)");
  paths.add_output(o.output, "-o");
  paths.check();
  std::vector<std::filesystem::path> inputs(o.inputs.begin(), o.inputs.end());
  std::vector<std::string> warnings;
  const engine::MotionData data = io::import_bvh_paths(inputs, unit, &warnings);
  for (const std::string& w : warnings) spdlog::warn("{}", w);

  io::WriteOptions w;
  w.mode = io::WriteMode::frames;
  w.quat_order = *io::parse_quat_order(o.quat_order);
  w.layout.gzip_level = o.compression == "gzip" ? 4 : -1;
  w.layout.shuffle = o.compression == "gzip";
  w.command = "import bvh";
  io::Hdf5Writer writer(o.output, data.header, w);
  engine::MemorySource source(data, w.layout.chunk_frames);
  engine::copy_frames(source, writer, 8 * w.layout.chunk_frames);
  spdlog::info("wrote {}: {} clips, {} frames, {} joints", o.output, data.header.clips.size(), data.header.num_frames,
               data.header.num_joints());
}

void export_bvh(const ExportOptions& o) {
  apply_verbosity(o.quiet, o.log_level);
  const io::LengthUnit unit = unit_or_usage_error(o.unit);
  io::preflight_hdf5_input(o.input);
  io::Hdf5Reader reader(o.input);
  const engine::MotionHeader& header = reader.header();
  std::vector<std::size_t> clips;
  for (std::size_t k = 0; k < header.clips.size(); ++k)
    if (o.clip.empty() || header.clips[k].name == o.clip) clips.push_back(k);
  if (clips.empty()) throw io::Error(io::ErrorKind::bad_data, o.input + ":/clips/name: no clip named " + o.clip);

  // one named clip to a .bvh path (or into a folder); all clips into a folder
  const std::filesystem::path out(o.output);
  const bool single_file = !o.clip.empty() && out.extension() == ".bvh";
  if (!single_file) std::filesystem::create_directories(out);
  // every file is checked against the input and the others before the first is written
  std::vector<std::string> files;
  OutputPaths paths(o.force);
  paths.add_input(o.input, "the input file (the positional argument)");
  for (const std::size_t k : clips) {
    files.push_back(single_file ? out.string() : (out / (header.clips[k].name + ".bvh")).string());
    paths.add_output(files.back(), "-o");
  }
  paths.check();
  engine::FrameBlock frames;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const engine::ClipInfo& clip = header.clips[clips[i]];
    reader.read(clip.start, clip.length, frames);
    frames.begin = clip.start;
    std::ostringstream text;
    io::write_bvh(text, header, clips[i], frames, unit);
    io::write_file_atomically(files[i], text.str());
    spdlog::info("wrote {} ({} frames)", files[i], clip.length);
  }
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto o = std::make_shared<ImportOptions>();
  CLI::App* import = app.add_subcommand("import", "Import motion files into the HDF5 format");
  import->require_subcommand(1);
  CLI::App* cmd = import->add_subcommand("bvh", "BVH files or folders (searched recursively) into one dataset");
  cmd->add_option("inputs", o->inputs, "BVH files or folders")->required();
  cmd->add_option("-o,--output", o->output, "Output HDF5 file")->required();
  cmd->add_option("--unit", o->unit, "Length unit of the files: cm, m, mm, in or meters per unit (CMU: 0.056)")
      ->capture_default_str();
  cmd->add_option("--quat-order", o->quat_order, "Quaternion order to store (MuJoCo / Isaac Lab users: wxyz)")
      ->check(CLI::IsMember({"xyzw", "wxyz"}))
      ->capture_default_str();
  cmd->add_option("--compression", o->compression, "none or gzip")->check(CLI::IsMember({"none", "gzip"}))->capture_default_str();
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force);
  cmd->callback([o] { import_bvh(*o); });
}

void add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* exp = app.add_subcommand("export", "Export clips of an HDF5 dataset to other formats");
  exp->require_subcommand(1);
  CLI::App* cmd = exp->add_subcommand("bvh", "Clips as BVH files (one named clip, or all into a folder)");
  cmd->add_option("input", o->input, "Motion dataset (declash.motion HDF5)")->required();
  cmd->add_option("-o,--output", o->output, "Output folder, or a .bvh file with --clip")->required();
  cmd->add_option("--clip", o->clip, "Only this clip (by name)");
  cmd->add_option("--unit", o->unit, "Length unit to write: cm, m, mm, in or meters per unit")->capture_default_str();
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force);
  cmd->callback([o] { export_bvh(*o); });
}

}  // namespace declash::cli
