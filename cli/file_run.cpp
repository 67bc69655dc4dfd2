#include "cli/file_run.hpp"

#include <oneapi/tbb/global_control.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <new>

#include "cli/output_paths.hpp"
#include "cli/run_report.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "engine/pipeline/part_range.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "io/hdf5_parts.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"

namespace declash::cli {
namespace {

// Detection without --frames-out writes nothing.
class NullSink final : public engine::FrameSink {
 public:
  void write(const engine::FrameBlock&, std::span<const engine::FrameStats>) override {}
  void finish(const engine::RunSummary&) override {}
};

}  // namespace

engine::RunSummary run_file(const FileRun& o) {
  OutputPaths paths(o.force);
  paths.add_input(o.input, "the input file (the positional argument)");
  paths.add_output(o.output, o.repair ? "-o" : "--frames-out");
  paths.add_json_output(o.json);
  if (!o.report.empty()) {
    if (o.output.empty()) throw CLI::ValidationError("--report", "a check's report reads its tables from --frames-out FILE: give one");
    if (o.part.given()) throw CLI::ValidationError("--report", "a part has no whole-corpus report: run declash report on the merged file");
    paths.add_output(o.report, "--report");
  }
  paths.check();
  // a derived file (repair, --frames-out) copies the input's objects: the preflight child reads those too
  io::preflight_hdf5_input(o.input, o.output.empty() ? io::PreflightScope::reader : io::PreflightScope::reader_and_copies);
  io::Hdf5Reader reader(o.input);
  // the seed method keeps the paper's pair rule; every other run also skips rest overlaps and degenerate bones
  RunOptions run = o.run;
  const bool seed_method = o.repair && run.params.method == engine::Method::seed;
  ResolvedModel model = resolve_model(o.model, reader.header().skeleton, run.params, !seed_method);
  add_rigid_pairs(reader, model, run.params, run.threads);

  io::WriteOptions write_options;
  write_options.mode = o.repair ? io::WriteMode::repaired : io::WriteMode::stats_only;
  write_options.command = o.repair ? "repair" : "check";
  write_options.input_name = std::filesystem::path(o.input).filename().string();
  write_options.shapes = model.custom ? &model.skeleton : nullptr;
  write_options.provenance_text = model.provenance;
  const engine::MotionHeader& header = reader.header();
  engine::PartRange part{0, 1, 0, static_cast<std::int64_t>(header.clips.size()), 0, header.num_frames};
  if (o.part.given()) {
    if (o.output.empty()) throw CLI::ValidationError("--part", o.part.from + ": a part needs an output file to merge");
    if (static_cast<std::size_t>(o.part.count) > std::max<std::size_t>(1, header.clips.size()))
      throw CLI::ValidationError("--part", o.part.from + ": " + o.input + " has " + std::to_string(header.clips.size()) +
                                               " clips, and a part is whole clips: split it into at most that many parts");
    part = engine::part_range(header, o.part.index, o.part.count);
    engine::InputChecksum skeleton;
    skeleton.add_skeleton(header);
    for (auto& attribute : io::part_provenance(part, header, io::input_fingerprint(reader), skeleton.skeleton_hash()))
      write_options.provenance_text.push_back(std::move(attribute));
    // merge replaces the radii again as this run does (the part's /skeleton already holds them)
    write_options.provenance_text.emplace_back("part_shapes_replaced", model.custom ? "1" : "0");
    write_options.frame_begin = part.frame_begin;
    write_options.frame_end = part.frame_end;
  }
  std::unique_ptr<engine::FrameSink> sink;
  if (o.part.given())
    sink = std::make_unique<io::PartSink>(std::make_unique<io::Hdf5Writer>(o.output, reader, write_options), o.output,
                                          part.frame_begin, part.frames());
  else if (!o.output.empty()) sink = std::make_unique<io::Hdf5Writer>(o.output, reader, write_options);
  else sink = std::make_unique<NullSink>();
  ReportTapSink* tap = nullptr;
  if (!o.report.empty()) {
    auto wrapped = std::make_unique<ReportTapSink>(std::move(sink), header);
    tap = wrapped.get();
    sink = std::move(wrapped);
  }

  spdlog::info("{} {}: {} frames, {} clips, {} joints{}", o.repair ? "repair" : "check", o.input, header.num_frames,
               header.clips.size(), header.num_joints(),
               o.repair ? std::string(", method ") + engine::method_name(run.params.method) : std::string());
  if (o.part.given())
    spdlog::info("part {} ({}): clips [{}, {}), frames [{}, {}), {} frames", o.part.label(), o.part.from, part.clip_begin,
                 part.clip_end, part.frame_begin, part.frame_end, part.frames());
  engine::PipelineOptions pipeline;
  pipeline.repair = o.repair;
  pipeline.threads = o.run.threads;
  pipeline.batch_frames = o.run.batch_frames;
  pipeline.shard_frames = o.run.shard_frames;
  pipeline.shapes = model.custom ? &model.skeleton : nullptr;
  pipeline.pair_rules = model.rules;
  pipeline.progress = o.progress;
  pipeline.frames_computed = o.frames_computed;
  pipeline.frame_begin = part.frame_begin;
  pipeline.frame_end = part.frame_end;
  // the total, so that computed frames show before a shard is written
  if (o.progress) o.progress(0, part.frames());

  const auto start = std::chrono::steady_clock::now();
  // TBB's workers are joined when the run is over, before the reader they read through is destroyed:
  // ThreadSanitizer cannot see the uninstrumented libtbb's synchronisation, but it sees the join
  tbb::task_scheduler_handle workers{tbb::attach{}};
  engine::RunSummary summary = engine::run_pipeline(reader, *sink, run.params, pipeline);
  (void)tbb::finalize(workers, std::nothrow);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (tap != nullptr) write_run_report(o.report, o.output, reader, tap->take_pass());
  return summary;
}

}  // namespace declash::cli
