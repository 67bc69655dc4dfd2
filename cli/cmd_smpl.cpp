// declash import smpl / declash export smpl: SMPL-family .npz clips (AMASS SMPL+H, SMPL-X, AIST++) in
// and out of the HDF5 format. Import scans every file's headers first (in parallel) to size the
// dataset, then parses the files in parallel and writes them in order (oneTBB parallel_pipeline, a few
// files in flight: flat memory for any folder size).

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/number_text.hpp"
#include "cli/output_paths.hpp"
#include "cli/progress.hpp"
#include "engine/pipeline/run_summary.hpp"
#include "io/atomic_file.hpp"
#include "io/error.hpp"
#include "io/hdf5_handle.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"
#include "io/npz_source.hpp"
#include "io/smpl_export.hpp"
#include "io/smpl_import.hpp"

namespace declash::cli {
namespace {

struct SmplImportFlags {
  std::vector<std::string> inputs;
  std::string output;
  std::string layout = "auto";
  std::string body_model;
  double fps = 0.0;
  int threads = 0;
  std::string quat_order = "xyzw";
  std::string compression = "none";
  bool skip_bad = false;
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
};

struct SmplExportFlags {
  std::string input;
  std::string output;
  std::string clip;
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
};

// the clips' buffers, recycled from the writing stage back to the parsing one: after the first few files
// a clip is read into memory that is already allocated and faulted in (at most one per file in flight)
class ClipBufferPool {
 public:
  io::SmplClipData take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return {};
    io::SmplClipData data = std::move(free_.back());
    free_.pop_back();
    return data;
  }
  void give(io::SmplClipData data) {
    const std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(data));
  }

 private:
  std::mutex mutex_;
  std::vector<io::SmplClipData> free_;
};

// one parsed file in flight between the parallel and the writing stage
struct Parsed {
  std::size_t index = 0;  // into the good sources
  io::SmplClipData data;
  std::optional<io::Error> error;
};

engine::MotionHeader smpl_header(const std::vector<io::SmplSource>& sources, const std::vector<io::SmplClipInfo>& infos,
                                 const std::vector<std::size_t>& good, const io::SmplBodyModel* model) {
  engine::MotionHeader header;
  header.skeleton = io::smpl24_mean_skeleton();
  if (model != nullptr) header.skeleton.joint_offset = io::smpl_offsets(*model, {});  // the template's
  for (const std::size_t i : good) {
    engine::ClipInfo clip;
    clip.name = sources[i].clip_name;
    clip.start = header.num_frames;
    clip.length = infos[i].frames;
    clip.fps = infos[i].fps;
    header.num_frames += clip.length;
    header.clips.push_back(clip);
    if (model != nullptr) header.clip_joint_offset.insert(header.clip_joint_offset.end(), infos[i].offsets.begin(), infos[i].offsets.end());
  }
  return header;
}

// Writes the good sources; returns false when, with --skip-bad, a file failed to parse (added to *bad
// by index, the temporary output dropped): the caller runs again without it.
bool write_smpl_dataset(const SmplImportFlags& o, const std::vector<io::SmplSource>& sources,
                        const std::vector<io::SmplClipInfo>& infos, const std::vector<std::size_t>& good,
                        const io::SmplImportOptions& options, std::vector<std::pair<std::size_t, std::string>>* bad) {
  const engine::MotionHeader header = smpl_header(sources, infos, good, options.body_model);
  io::WriteOptions w;
  w.mode = io::WriteMode::frames;
  w.quat_order = *io::parse_quat_order(o.quat_order);
  w.layout.gzip_level = o.compression == "gzip" ? 4 : -1;
  w.layout.shuffle = o.compression == "gzip";
  w.command = "import smpl";
  auto writer = std::make_unique<io::Hdf5Writer>(o.output, header, w);
  Progress progress("import smpl", o.quiet);
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  tbb::task_arena arena(threads);
  std::size_t next = 0;
  std::int64_t done = 0;
  bool failed = false;
  engine::FrameBlock block;
  ClipBufferPool pool;
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<std::size_t>(2 * threads + 2),
        tbb::make_filter<void, std::shared_ptr<Parsed>>(tbb::filter_mode::serial_in_order,
                                                        [&](tbb::flow_control& fc) -> std::shared_ptr<Parsed> {
                                                          if (next == good.size() || failed) {
                                                            fc.stop();
                                                            return nullptr;
                                                          }
                                                          auto p = std::make_shared<Parsed>();
                                                          p->index = next++;
                                                          return p;
                                                        }) &
            tbb::make_filter<std::shared_ptr<Parsed>, std::shared_ptr<Parsed>>(
                tbb::filter_mode::parallel,
                [&](std::shared_ptr<Parsed> p) {
                  const std::size_t i = good[p->index];
                  try {
                    const io::NpzReader npz = io::NpzReader::open_file(sources[i].file.string());
                    p->data = pool.take();
                    io::read_smpl_file(npz, infos[i], options, p->data);
                  } catch (const io::Error& e) {
                    p->error = e;
                  }
                  return p;
                }) &
            tbb::make_filter<std::shared_ptr<Parsed>, void>(tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Parsed> p) {
              if (failed) return;
              const std::size_t i = good[p->index];
              if (p->error) {
                if (!o.skip_bad) throw *p->error;
                bad->emplace_back(i, p->error->what());
                failed = true;
                return;
              }
              const engine::ClipInfo& clip = header.clips[p->index];
              block.begin = clip.start;
              block.count = clip.length;
              block.stored_hash.clear();
              block.local_rotation = std::move(p->data.local_rotation);
              block.root_translation = std::move(p->data.root_translation);
              writer->write(block, {});
              {
                const io::h5::LibraryScope library;
                io::write_npz_source(writer->file_id(), clip.name, io::smpl_layout_name(infos[i].layout),
                                     sources[i].file.string(), p->data.arrays, o.output);
              }
              p->data.local_rotation = std::move(block.local_rotation);
              p->data.root_translation = std::move(block.root_translation);
              pool.give(std::move(p->data));
              done += clip.length;
              progress.update(done, header.num_frames);
            }));
  });
  if (failed) return false;  // the writer's destructor removes its temporary
  engine::RunSummary summary;
  writer->finish(summary);
  progress.finish();
  spdlog::info("wrote {}: {}, {} frames, {} joints", o.output, count_noun(static_cast<long long>(header.clips.size()), "clip"),
               header.num_frames, header.num_joints());
  return true;
}

void import_smpl(const SmplImportFlags& o) {
  apply_verbosity(o.quiet, o.log_level);
  const auto started = std::chrono::steady_clock::now();
  io::SmplImportOptions options;
  if (o.layout != "auto") options.layout = io::parse_smpl_layout(o.layout);
  options.fps = o.fps;
  OutputPaths paths(o.force);
  for (const std::string& input : o.inputs) paths.add_input(input, "an input (a positional argument)");
  if (!o.body_model.empty()) paths.add_input(o.body_model, "--body-model");
  paths.add_output(o.output, "-o");
  paths.check();
  std::optional<io::SmplBodyModel> model;
  if (!o.body_model.empty()) {
    model = io::load_smpl_body_model(o.body_model);
    options.body_model = &*model;
  }
  std::vector<std::string> shape_files;
  const std::vector<io::SmplSource> sources =
      io::collect_smpl_sources(std::vector<std::filesystem::path>(o.inputs.begin(), o.inputs.end()), &shape_files);
  if (!shape_files.empty())
    spdlog::info("left out {} (AMASS body shapes, no motion), e.g. {}",
                 count_noun(static_cast<long long>(shape_files.size()), "shape.npz file"), shape_files.front());

  // pass 1: headers only, in parallel
  std::vector<io::SmplClipInfo> infos(sources.size());
  std::vector<std::optional<io::Error>> errors(sources.size());
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(std::size_t(0), sources.size(), [&](std::size_t i) {
      try {
        infos[i] = io::scan_smpl_file(io::NpzReader::open_file(sources[i].file.string()), options);
      } catch (const io::Error& e) {
        errors[i] = e;
      }
    });
  });
  std::vector<std::pair<std::size_t, std::string>> bad;
  std::vector<std::size_t> good;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (!errors[i]) {
      good.push_back(i);
      continue;
    }
    if (!o.skip_bad) {
      if (sources.size() > 1)
        throw io::Error(errors[i]->kind(), std::string(errors[i]->what()) + " (--skip-bad imports the other files)");
      throw *errors[i];
    }
    bad.emplace_back(i, errors[i]->what());
  }
  // pass 2; a file that fails only now (a NaN pose) is dropped and the dataset written again without it
  while (true) {
    if (good.empty()) throw io::Error(io::ErrorKind::bad_data, "no file could be imported (" + count_noun(static_cast<long long>(bad.size()), "bad file") + ")");
    const std::size_t before = bad.size();
    if (write_smpl_dataset(o, sources, infos, good, options, &bad)) break;
    for (std::size_t b = before; b < bad.size(); ++b) good.erase(std::find(good.begin(), good.end(), bad[b].first));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::int64_t frames = 0;
  for (const std::size_t i : good) frames += infos[i].frames;
  spdlog::info("import smpl: {} frames of {} in {:.2f} s ({}/s, {} threads)", frames,
               count_noun(static_cast<long long>(good.size()), "file"), seconds, format_count(static_cast<double>(frames) / std::max(seconds, 1e-9)), threads);
  if (!bad.empty()) {
    std::sort(bad.begin(), bad.end());
    spdlog::warn("skipped {} (--skip-bad):", count_noun(static_cast<long long>(bad.size()), "bad file"));
    for (const auto& b : bad) spdlog::warn("  {}", b.second);
  }
}

void export_smpl(const SmplExportFlags& o) {
  apply_verbosity(o.quiet, o.log_level);
  io::preflight_hdf5_input(o.input);
  io::Hdf5Reader reader(o.input);
  const engine::MotionHeader& header = reader.header();
  const io::SmplExporter exporter(o.input);
  std::vector<std::size_t> clips;
  for (std::size_t k = 0; k < header.clips.size(); ++k)
    if (o.clip.empty() || header.clips[k].name == o.clip) clips.push_back(k);
  if (clips.empty()) throw CLI::ValidationError("--clip: " + o.input + " has no clip named '" + o.clip + "'");
  for (const std::size_t k : clips)
    if (!exporter.has_clip(header.clips[k].name))
      throw io::Error(io::ErrorKind::bad_data, o.input + ": clip '" + header.clips[k].name +
                                                   "' has no /source/npz/" + header.clips[k].name + " (it was not imported from .npz)");
  check_output_folder(o.output);
  const std::filesystem::path out(o.output);
  std::vector<std::string> files;
  OutputPaths paths(o.force);
  paths.add_input(o.input, "the input file (the positional argument)");
  for (const std::size_t k : clips) {
    files.push_back((out / (header.clips[k].name + ".npz")).string());
    std::filesystem::create_directories(std::filesystem::path(files.back()).parent_path());
    paths.add_output(files.back(), "-o");
  }
  paths.check();
  engine::FrameBlock frames;
  std::int64_t changed_total = 0;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const engine::ClipInfo& clip = header.clips[clips[i]];
    reader.read(clip.start, clip.length, frames);
    std::int64_t changed = 0;
    const std::vector<io::NpzEntry> arrays = exporter.clip_arrays(clip.name, frames, &changed);
    io::write_file_atomically(files[i], io::write_npz(arrays));
    changed_total += changed;
    spdlog::debug("wrote {} ({} frames, {} joint rotations changed)", files[i], clip.length, changed);
  }
  spdlog::info("wrote {} into {} ({} joint rotations differ from the source)", count_noun(static_cast<long long>(files.size()), "file"),
               o.output, changed_total);
}

}  // namespace

void add_import_smpl_command(CLI::App& import) {
  auto o = std::make_shared<SmplImportFlags>();
  CLI::App* cmd = import.add_subcommand("smpl", "SMPL-family .npz clips (AMASS SMPL+H / SMPL-X, AIST++) or folders into one dataset");
  cmd->add_option("inputs", o->inputs, ".npz files or folders (searched recursively; clip name = path relative to the folder)")->required();
  cmd->add_option("-o,--output", o->output, "Output HDF5 file")->required();
  cmd->add_option("--layout", o->layout, "auto (from the keys), smplh, smplx or aist")
      ->check(CLI::IsMember({"auto", "smplh", "smplx", "aist"}))
      ->capture_default_str();
  cmd->add_option("--body-model", o->body_model,
                  "SMPL-family model .npz (v_template, shapedirs, J_regressor, kintree_table): per-clip bone offsets from betas");
  cmd->add_option("--fps", o->fps, "Frame rate, overriding the files' (AIST++: 60 unless given)")->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->threads, "Parsing threads (0: all cores)")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--quat-order", o->quat_order, "Quaternion order to store")->check(CLI::IsMember({"xyzw", "wxyz"}))->capture_default_str();
  cmd->add_option("--compression", o->compression, "none or gzip")->check(CLI::IsMember({"none", "gzip"}))->capture_default_str();
  cmd->add_flag("--skip-bad", o->skip_bad, "Leave out (and list at the end) files that cannot be imported, instead of stopping");
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force);
  cmd->callback([o] { import_smpl(*o); });
}

void add_export_smpl_command(CLI::App& exp) {
  auto o = std::make_shared<SmplExportFlags>();
  CLI::App* cmd = exp.add_subcommand("smpl", "Clips imported from .npz back as .npz files (same keys, dtypes, shapes) into a folder");
  cmd->add_option("input", o->input, "Motion dataset (declash.motion HDF5) made by import smpl, or its repair")->required();
  cmd->add_option("-o,--output", o->output, "Output folder (clip names with '/' make sub-folders)")->required();
  cmd->add_option("--clip", o->clip, "Only this clip (by name)");
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force);
  cmd->callback([o] { export_smpl(*o); });
}

}  // namespace declash::cli
