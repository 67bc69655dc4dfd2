// declash import bvh / declash export bvh: BVH files in and out of the HDF5 format.

#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/number_text.hpp"
#include "cli/output_paths.hpp"
#include "engine/pipeline/copy_frames.hpp"
#include "engine/pipeline/memory_frames.hpp"
#include "io/bvh_import.hpp"
#include "io/bvh_source.hpp"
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
  bool force = false;            // replace existing outputs; import an implausible body height after --unit
  bool skip_mismatched = false;  // leave out files whose topology differs from the first
  int threads = 0;               // 0: all cores
};

struct ExportOptions {
  std::string input;
  std::string output;
  std::string clip;
  std::string unit = "cm";
  bool unit_given = false;
  bool canonical = false;  // declash's own layout even when the file keeps the source's (/source/bvh)
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
};

io::LengthUnit unit_or_usage_error(const std::string& text) {
  const std::optional<io::LengthUnit> unit = io::parse_length_unit(text);
  if (!unit) throw CLI::ValidationError("--unit", "expected cm, m, mm, in or a positive factor, got " + text);
  return *unit;
}

std::string meters(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f m", value);
  return text;
}

// A body this tall after unit conversion means a wrong --unit (DESIGN: meters); refused unless --force.
constexpr double kMinBodyHeight = 0.3, kMaxBodyHeight = 3.0;

void refuse_implausible_heights(const io::BvhImportFacts& facts, const ImportOptions& o) {
  std::string problem;
  if (facts.max_height > kMaxBodyHeight)
    problem = facts.max_height_file + " is " + meters(facts.max_height) + " tall (more than " + meters(kMaxBodyHeight) + ")";
  else if (facts.min_height < kMinBodyHeight)
    problem = facts.min_height_file + " is " + meters(facts.min_height) + " tall (less than " + meters(kMinBodyHeight) + ")";
  if (problem.empty()) return;
  if (o.force) {
    spdlog::warn("--unit {}: {}; importing anyway (--force)", o.unit, problem);
    return;
  }
  // exit 65: the data do not fit the unit given (a 2000-joint chain is as refused as a wrong --unit)
  throw io::Error(io::ErrorKind::bad_data, "--unit " + o.unit + " looks wrong: after conversion " + problem +
                                               "; give the files' unit (cm, m, mm, in or meters per unit, CMU: 0.056), "
                                               "or --force to import anyway");
}

void write_dataset(const engine::MotionData& data, const io::BvhSourceSet& layout, const std::string& output,
                   const ImportOptions& o) {
  io::WriteOptions w;
  // the files' own layout, so export bvh can give them back as they were written
  w.write_extra = [&layout, &o](io::h5::Id file, io::h5::Id gcpl, io::h5::Id dcpl, const std::string& path) {
    io::write_bvh_source(file, gcpl, dcpl, layout, path, o.threads);
  };
  w.mode = io::WriteMode::frames;
  w.quat_order = *io::parse_quat_order(o.quat_order);
  w.layout.gzip_level = o.compression == "gzip" ? 4 : -1;
  w.layout.shuffle = o.compression == "gzip";
  w.command = "import bvh";
  io::Hdf5Writer writer(output, data.header, w);
  engine::MemorySource source(data, w.layout.chunk_frames);
  engine::copy_frames(source, writer, 8 * w.layout.chunk_frames);
  spdlog::info("wrote {}: {}, {} frames, {} joints", output, count_noun(static_cast<long long>(data.header.clips.size()), "clip"),
               data.header.num_frames, data.header.num_joints());
}

// -o naming a folder (an existing one, or a path ending in '/'): one dataset per topology in it
bool output_is_folder(const std::string& output) {
  std::error_code error;
  return (!output.empty() && output.back() == '/') || std::filesystem::is_directory(output, error);
}

void import_bvh(ImportOptions o) {
  apply_verbosity(o.quiet, o.log_level);
  o.threads = usable_threads(o.threads);
  const io::LengthUnit unit = unit_or_usage_error(o.unit);
  const bool by_topology = output_is_folder(o.output);
  std::vector<std::filesystem::path> inputs(o.inputs.begin(), o.inputs.end());
  const std::vector<io::BvhSource> sources = io::collect_bvh_sources(inputs);
  // the inputs are the files found too: -o inside an input folder must not replace one of them
  auto add_inputs = [&](OutputPaths& paths) {
    for (const std::string& input : o.inputs) paths.add_input(input, "an input (a positional argument)");
    for (const io::BvhSource& source : sources) paths.add_input(source.file.string(), "an input (a BVH file found)");
  };
  OutputPaths paths(o.force);
  add_inputs(paths);
  if (by_topology) check_output_folder(o.output);
  else paths.add_output(o.output, "-o");
  paths.check();
  std::vector<std::string> warnings;
  io::BvhImportFacts facts;
  facts.skip_mismatched = o.skip_mismatched;
  if (!by_topology) {
    io::BvhSourceSet layout;
    const engine::MotionData data = io::import_bvh(sources, unit, &warnings, &facts, &layout, o.threads);
    for (const std::string& w : warnings) spdlog::warn("{}", w);
    refuse_implausible_heights(facts, o);
    if (!facts.skipped.empty()) {
      spdlog::warn("skipped {} whose topology differs from the first file's (--skip-mismatched):",
                   count_noun(static_cast<long long>(facts.skipped.size()), "file"));
      for (const std::string& file : facts.skipped) spdlog::warn("  {}", file);
    }
    write_dataset(data, layout, o.output, o);
    return;
  }
  std::vector<io::BvhTopologyDataset> datasets = io::import_bvh_by_topology(sources, unit, &warnings, &facts, o.threads);
  for (const std::string& w : warnings) spdlog::warn("{}", w);
  refuse_implausible_heights(facts, o);
  // every dataset file is checked against the inputs and the others before the first is written
  OutputPaths files_paths(o.force);
  add_inputs(files_paths);
  std::vector<std::string> files;
  for (const io::BvhTopologyDataset& d : datasets) {
    files.push_back((std::filesystem::path(o.output) / (d.name + ".h5")).string());
    files_paths.add_output(files.back(), "-o");
  }
  std::filesystem::create_directories(o.output);
  files_paths.check();
  std::vector<std::string> written;
  for (std::size_t i = 0; i < datasets.size(); ++i) {
    const io::BvhTopologyDataset& d = datasets[i];
    write_dataset(d.data, d.layout, files[i], o);
    written.push_back(files[i] + ": " + count_noun(static_cast<long long>(d.files.size()), "file") + ", " +
                      std::to_string(d.data.header.num_joints()) + " joints, first " + d.files.front());
  }
  std::printf("%s in %s, one per topology:\n", count_noun(static_cast<long long>(written.size()), "dataset").c_str(),
              o.output.c_str());
  for (const std::string& line : written) std::printf("  %s\n", line.c_str());
}

// the names of the file's clips, for a message: the first 20 and how many more
std::string clip_list(const engine::MotionHeader& header) {
  constexpr std::size_t kListed = 20;
  std::string list;
  for (std::size_t k = 0; k < std::min(kListed, header.clips.size()); ++k) list += (k ? ", " : "") + header.clips[k].name;
  if (header.clips.size() > kListed) list += ", ... and " + std::to_string(header.clips.size() - kListed) + " more";
  return list;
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
  if (clips.empty())
    throw CLI::ValidationError("--clip: " + o.input + " has no clip named '" + o.clip + "'; its " +
                               count_noun(static_cast<long long>(header.clips.size()), "clip") + ": " + clip_list(header));

  // a .bvh output is one file: one clip (named, or the file's only one); anything else is a folder
  const std::filesystem::path out(o.output);
  const bool single_file = out.extension() == ".bvh" || out.extension() == ".BVH";
  if (single_file && clips.size() > 1)
    throw CLI::ValidationError("-o " + o.output + ": a .bvh file holds one clip, but " + o.input + " has " +
                               count_noun(static_cast<long long>(clips.size()), "clip") +
                               ": give --clip NAME to export one, or a folder for all");
  if (single_file) check_output_path(o.output);
  else check_output_folder(o.output);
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
  // the source layout (/source/bvh) unless --canonical, or a --unit other than the import's asks for ours
  std::optional<io::BvhSourceSet> layout;
  if (!o.canonical) layout = io::read_bvh_source(o.input, header);
  if (layout && o.unit_given && unit.meters_per_unit != layout->unit.meters_per_unit) {
    spdlog::info("--unit {} differs from the unit the files were imported with ({}): writing declash's layout, "
                 "not the files' own", o.unit, layout->unit.name);
    layout.reset();
  }
  engine::FrameBlock frames;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const engine::ClipInfo& clip = header.clips[clips[i]];
    reader.read(clip.start, clip.length, frames);
    frames.begin = clip.start;
    std::ostringstream text;
    std::string how;
    if (layout) {
      const io::BvhRestoreFacts facts = io::write_bvh_source_layout(text, *layout, header, clips[i], frames);
      how = ", source layout: " + std::to_string(facts.frames_verbatim) + " as written, " +
            std::to_string(facts.frames_rewritten) + " rewritten";
      if (!facts.unwritable_joints.empty()) {
        std::string names;
        for (const std::string& n : facts.unwritable_joints) names += (names.empty() ? "" : ", ") + n;
        spdlog::warn("{}: {} changed, but its channels in the source cannot hold the change (a rotation needs three "
                     "rotation channels, a translation position channels); its source values are kept: give "
                     "--canonical to write every change", files[i], names);
      }
    } else {
      io::write_bvh(text, header, clips[i], frames, unit);
    }
    io::write_file_atomically(files[i], text.str());
    spdlog::info("wrote {} ({} frames{})", files[i], clip.length, how);
  }
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto o = std::make_shared<ImportOptions>();
  CLI::App* import = app.add_subcommand("import", "Import motion files into the HDF5 format");
  import->require_subcommand(1);
  CLI::App* cmd = import->add_subcommand("bvh", "BVH files or folders (searched recursively) into one dataset");
  cmd->add_option("inputs", o->inputs, "BVH files or folders")->required();
  cmd->add_option("-o,--output", o->output,
                  "Output HDF5 file, or a folder (an existing one, or ending in /) for one dataset per topology")
      ->required();
  cmd->add_option("--unit", o->unit, "Length unit of the files: cm, m, mm, in or meters per unit (CMU: 0.056)")
      ->capture_default_str();
  cmd->add_option("--quat-order", o->quat_order, "Quaternion order to store (MuJoCo / Isaac Lab users: wxyz)")
      ->check(CLI::IsMember({"xyzw", "wxyz"}))
      ->capture_default_str();
  cmd->add_option("--compression", o->compression, "none or gzip")->check(CLI::IsMember({"none", "gzip"}))->capture_default_str();
  cmd->add_option("--threads", o->threads,
                  "Threads that read, parse and deflate the files (0: all cores; the output is the same for any)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--skip-mismatched", o->skip_mismatched,
                "Leave out (and list) files whose skeleton differs from the first file's, instead of stopping");
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force, "; import even when --unit gives a body under 0.3 m or over 3 m");
  cmd->callback([o] { import_bvh(*o); });
  add_import_smpl_command(*import);
  add_import_robot_command(*import);
}

void add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* exp = app.add_subcommand("export", "Export clips of an HDF5 dataset to other formats");
  exp->require_subcommand(1);
  CLI::App* cmd = exp->add_subcommand("bvh", "Clips as BVH files (one named clip, or all into a folder)");
  cmd->add_option("input", o->input, "Motion dataset (declash.motion HDF5)")->required();
  cmd->add_option("-o,--output", o->output, "Output folder, or a .bvh file for one clip (--clip, or a one-clip file)")
      ->required();
  cmd->add_option("--clip", o->clip, "Only this clip (by name)");
  CLI::Option* unit = cmd->add_option("--unit", o->unit,
                                      "Length unit to write: cm, m, mm, in or meters per unit (another unit than the "
                                      "import's writes declash's layout)")
                          ->capture_default_str();
  cmd->add_flag("--canonical", o->canonical,
                "Write declash's layout (6-channel root, ZYX rotations) even for clips imported from BVH, whose "
                "own hierarchy and channels are restored by default");
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force);
  cmd->callback([o, unit] {
    o->unit_given = unit->count() > 0;
    export_bvh(*o);
  });
  add_export_smpl_command(*exp);
  add_export_robot_command(*exp);
}

}  // namespace declash::cli
