// declash check / declash repair: the engine over a whole HDF5 file through the oneTBB pipeline.

#include <oneapi/tbb/global_control.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <new>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/model_options.hpp"
#include "cli/output_paths.hpp"
#include "cli/progress.hpp"
#include "cli/report.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "io/error.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"

namespace declash::cli {
namespace {

struct CheckRepairOptions {
  RunOptions run;
  ModelOptions model;
  std::string input;
  std::string output;      // repair: the repaired file; check: --frames-out
  std::string json;
  bool force = false;
  bool exit_code = false;  // check: exit 1 when any frame collides
};

// Detection without --frames-out writes nothing.
class NullSink final : public engine::FrameSink {
 public:
  void write(const engine::FrameBlock&, std::span<const engine::FrameStats>) override {}
  void finish(const engine::RunSummary&) override {}
};

void run(CheckRepairOptions& o, bool repair) {
  apply_run_options(o.run);
  OutputPaths paths(o.force);
  paths.add_input(o.input, "the input file (the positional argument)");
  paths.add_output(o.output, repair ? "-o" : "--frames-out");
  paths.add_json_output(o.json);
  paths.check();
  // a derived file (repair, --frames-out) copies the input's objects: the preflight child reads those too
  io::preflight_hdf5_input(o.input, o.output.empty() ? io::PreflightScope::reader : io::PreflightScope::reader_and_copies);
  io::Hdf5Reader reader(o.input);
  // the seed method keeps the paper's pair rule; every other run also skips rest overlaps and degenerate bones
  const bool seed_method = repair && o.run.params.method == engine::Method::seed;
  ResolvedModel model = resolve_model(o.model, reader.header().skeleton, o.run.params, !seed_method);
  add_rigid_pairs(reader, model, o.run.params);

  io::WriteOptions write_options;
  write_options.mode = repair ? io::WriteMode::repaired : io::WriteMode::stats_only;
  write_options.command = repair ? "repair" : "check";
  write_options.input_name = std::filesystem::path(o.input).filename().string();
  write_options.shapes = model.custom ? &model.skeleton : nullptr;
  write_options.provenance_text = model.provenance;
  std::unique_ptr<engine::FrameSink> sink;
  if (!o.output.empty()) sink = std::make_unique<io::Hdf5Writer>(o.output, reader, write_options);
  else sink = std::make_unique<NullSink>();

  const char* verb = repair ? "repair" : "check";
  spdlog::info("{} {}: {} frames, {} clips, {} joints{}", verb, o.input, reader.header().num_frames,
               reader.header().clips.size(), reader.header().num_joints(),
               repair ? std::string(", method ") + engine::method_name(o.run.params.method) : std::string());
  Progress progress(verb, o.run.quiet);
  engine::PipelineOptions pipeline;
  pipeline.repair = repair;
  pipeline.threads = o.run.threads;
  pipeline.batch_frames = o.run.batch_frames;
  pipeline.shard_frames = o.run.shard_frames;
  pipeline.shapes = model.custom ? &model.skeleton : nullptr;
  pipeline.pair_rules = model.rules;
  pipeline.progress = [&](std::int64_t done, std::int64_t total) { progress.update(done, total); };
  pipeline.frames_computed = [&](std::int64_t frames) { progress.computed(frames); };
  progress.update(0, reader.header().num_frames);  // the total, so that computed frames show before a shard is written

  const auto start = std::chrono::steady_clock::now();
  engine::RunSummary summary = [&] {
    // TBB's workers are joined when the run is over, before the reader they read through is destroyed:
    // ThreadSanitizer cannot see the uninstrumented libtbb's synchronisation, but it sees the join
    tbb::task_scheduler_handle workers{tbb::attach{}};
    engine::RunSummary s = engine::run_pipeline(reader, *sink, o.run.params, pipeline);
    (void)tbb::finalize(workers, std::nothrow);
    return s;
  }();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.finish();

  const ReportContext context{verb, o.input, o.output};
  if (!o.json.empty()) write_json_output(o.json, format_json_summary(summary, context));
  // with `--json -` standard output carries the JSON alone, so the table goes to stderr
  if (!o.run.quiet) std::fputs(format_summary_table(summary, context).c_str(), is_standard_output(o.json) ? stderr : stdout);
  // as `git diff --exit-code`: 1 tells a pipeline that collisions were found (CLI11's RuntimeError carries it)
  if (!repair && o.exit_code && summary.total.colliding_before > 0) {
    std::fflush(stdout);
    throw CLI::RuntimeError(1);
  }
}

void add_common(CLI::App* cmd, CheckRepairOptions& o, bool repair) {
  cmd->add_option("input", o.input, "Motion dataset (declash.motion HDF5)")->required();
  cmd->add_option("--json", o.json, "Also write the JSON summary here (-: to standard output)");
  add_force_flag(*cmd, o.force);
  add_model_options(*cmd, o.run.params, o.run.checks);
  add_shape_options(*cmd, o.model, o.run.checks);
  add_repair_options(*cmd, o.run, !repair);
  add_logging_options(*cmd, o.run);
}

}  // namespace

void add_check_command(CLI::App& app) {
  auto options = std::make_shared<CheckRepairOptions>();
  CLI::App* cmd = app.add_subcommand("check", "Detect self-collisions (FK, broadphase, exact energies); changes nothing");
  add_common(cmd, *options, false);
  cmd->add_option("--frames-out", options->output, "Write per-frame, per-clip and per-pair statistics to this HDF5 file");
  cmd->add_flag("--exit-code", options->exit_code, "Exit with 1 when any frame collides (0 when none does), as git diff --exit-code");
  cmd->callback([options] { run(*options, false); });
}

void add_repair_command(CLI::App& app) {
  auto options = std::make_shared<CheckRepairOptions>();
  CLI::App* cmd = app.add_subcommand("repair", "Repair colliding frames and write the repaired dataset with statistics");
  add_common(cmd, *options, true);
  cmd->add_option("-o,--output", options->output, "Repaired dataset (written to a temporary, renamed when complete)")
      ->required();
  cmd->callback([options] { run(*options, true); });
}

}  // namespace declash::cli
