#pragma once
// Flags shared by the commands that run the engine: threads, batching, logging and every parameter.

#include <CLI/CLI.hpp>
#include <string>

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
};

// Adds --threads, --batch-frames, --shard-frames, --quiet, --log-level.
void add_logging_options(CLI::App& cmd, RunOptions& options);
// Adds -q/--quiet and --log-level, which every command accepts.
void add_verbosity_options(CLI::App& cmd, bool& quiet, std::string& log_level);
// Applies --quiet / --log-level to spdlog.
void apply_verbosity(bool quiet, const std::string& log_level);
// Puts the exit codes at the foot of the help of app and of every subcommand under it.
void add_exit_codes_to_help(CLI::App& app);
// Adds the engine parameters: --rho, --lambda, --exclude-depth, --step-size, --steps, --tolerance, ...
void add_engine_options(CLI::App& cmd, RunOptions& options, bool with_method);
// Throws io::Error(cannot_create) up front when `output` names a folder or lies in a missing folder,
// rather than after the whole run.
void check_output_path(const std::string& output);
// Applies --log-level / --quiet to spdlog; validates --method. Throws CLI::ValidationError on bad values.
void apply_run_options(RunOptions& options);

}  // namespace declash::cli
