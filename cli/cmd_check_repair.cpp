// declash check / declash repair: the engine over a whole HDF5 file through the oneTBB pipeline.

#include <cstdio>
#include <optional>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/file_run.hpp"
#include "cli/model_options.hpp"
#include "cli/mpi_run.hpp"
#include "cli/output_paths.hpp"
#include "cli/progress.hpp"
#include "cli/report.hpp"

namespace declash::cli {
namespace {

struct CheckRepairOptions {
  RunOptions run;
  ModelOptions model;
  std::string input;
  std::string output;      // repair: the repaired file; check: --frames-out
  std::string json;
  std::string report;      // --report PAGE.html
  bool force = false;
  bool exit_code = false;  // check: exit 1 when any frame collides
  std::string part;        // --part K/N, auto or auto/N
  bool mpi = false;        // repair --mpi: one part per MPI rank, rank 0 merges (cli/mpi_run.hpp)
};

void run(CheckRepairOptions& o, bool repair) {
  apply_run_options(o.run);
  const char* verb = repair ? "repair" : "check";
  Progress progress(verb, o.run.quiet);
  FileRun request;
  request.repair = repair;
  request.input = o.input;
  request.output = o.output;
  request.json = o.json;
  request.report = o.report;
  request.force = o.force;
  request.run = o.run;
  request.model = o.model;
  request.part = parse_part(o.part);
  if (request.part.given() && !repair && o.output.empty())
    throw CLI::ValidationError("--part", request.part.from + ": a check part is written with --frames-out, which merge joins");
  request.progress = [&](std::int64_t done, std::int64_t total) { progress.update(done, total); };
  request.frames_computed = [&](std::int64_t frames) { progress.computed(frames); };
  engine::RunSummary summary;
  if (o.mpi) {
    if (request.part.given()) throw CLI::ValidationError("--mpi", "each MPI rank computes its own part: drop --part");
    if (!o.report.empty())
      throw CLI::ValidationError("--report", "an MPI run's report: run declash report on the merged output");
    OutputPaths paths(o.force);  // every rank sees the same files: refuse before any rank computes
    paths.add_input(o.input, "the input file (the positional argument)");
    paths.add_output(o.output, "-o");
    paths.add_json_output(o.json);
    paths.check();
    std::optional<MergeResult> merged = run_repair_over_mpi(request);
    progress.finish();
    if (!merged) return;  // not rank 0
    summary = std::move(merged->summary);
  } else {
    summary = run_file(request);
    progress.finish();
  }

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
  cmd->add_option("--report", o.report,
                  repair ? "Also write the HTML report of this repair here (as declash report OUTPUT --original INPUT)"
                         : "Also write the HTML report of this check here (needs --frames-out; as declash report FRAMES_OUT --original INPUT)");
  add_force_flag(*cmd, o.force);
  add_model_options(*cmd, o.run.params, o.run.checks);
  add_shape_options(*cmd, o.model, o.run.checks);
  add_repair_options(*cmd, o.run, !repair);
  add_logging_options(*cmd, o.run);
  cmd->add_option("--part", o.part,
                  "Compute part K of N only (whole clips, balanced by frames) and write a part file for declash merge; "
                  "auto: from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX (auto/N gives the count)");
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
  cmd->add_flag("--mpi", options->mpi,
                "Under mpirun -n N: each rank repairs one part, rank 0 merges them into the output (OpenMPI builds)");
  cmd->callback([options] { run(*options, true); });
}

}  // namespace declash::cli
