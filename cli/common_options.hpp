#pragma once
// Flags shared by the commands that run the engine: threads, batching, logging and every parameter.

#include <CLI/CLI.hpp>
#include <string>

#include "cli/flag_checks.hpp"
#include "engine/params.hpp"

namespace declash::cli {

struct RunOptions {
  engine::Params params;
  std::string method = "separate";
  int threads = 0;            // 0: all cores
  int batch_frames = 64;
  std::int64_t shard_frames = 8192;
  bool quiet = false;
  std::string log_level = "info";
  FlagChecks checks;          // bounds and refusals, run by apply_run_options
};

// Adds --threads, --batch-frames, --shard-frames, --quiet, --log-level.
void add_logging_options(CLI::App& cmd, RunOptions& options);
// Adds -q/--quiet and --log-level, which every command accepts.
void add_verbosity_options(CLI::App& cmd, bool& quiet, std::string& log_level);
// Applies --quiet / --log-level to spdlog.
void apply_verbosity(bool quiet, const std::string& log_level);
// Puts the exit codes at the foot of the help of app and of every subcommand under it.
void add_exit_codes_to_help(CLI::App& app);
// Adds the collision model's parameters, which check, repair and compare share: --rho, --lambda,
// --exclude-depth, --exclude-rest-overlaps, --quat-tolerance, --renormalize.
void add_model_options(CLI::App& cmd, engine::Params& params, FlagChecks& checks);
// Adds the repair's parameters: --method, --step-size, --steps, --tolerance, --margin, --prior-weight,
// --falloff-frames. With for_check they are hidden and refused when given (they would do nothing).
void add_repair_options(CLI::App& cmd, RunOptions& options, bool for_check);
// Throws io::Error(cannot_create) up front when `output` names a folder or lies in a missing folder,
// rather than after the whole run.
void check_output_path(const std::string& output);
// The same for an output folder: it may not exist yet (it is created), but its parent folder must, as for
// every output file; a file of that name is refused.
void check_output_folder(const std::string& folder);
// Runs the flag checks, applies --log-level / --quiet to spdlog, validates --method and caps --threads
// (see usable_threads). Throws CLI::ValidationError on bad values.
void apply_run_options(RunOptions& options);
// The threads a run really gets: 0 (all cores) and anything above the cores this process may use become
// that number of cores, with one warning when a request was capped.
int usable_threads(int requested);

}  // namespace declash::cli
