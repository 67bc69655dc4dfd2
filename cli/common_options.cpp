#include "cli/common_options.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>

#include "cli/exit_codes.hpp"
#include "io/error.hpp"

namespace declash::cli {

void add_logging_options(CLI::App& cmd, RunOptions& o) {
  cmd.add_option("--threads", o.threads, "Worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  cmd.add_option("--batch-frames", o.batch_frames, "Frames per SoA batch (results do not depend on it)")
      ->check(CLI::Range(1, 65536))
      ->capture_default_str();
  cmd.add_option("--shard-frames", o.shard_frames,
                 "Frames per pipeline shard, rounded up to the HDF5 chunk (results do not depend on it)")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 30))
      ->capture_default_str();
  add_verbosity_options(cmd, o.quiet, o.log_level);
}

void add_verbosity_options(CLI::App& cmd, bool& quiet, std::string& log_level) {
  cmd.add_flag("-q,--quiet", quiet, "No progress and no log lines except errors");
  cmd.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
}

void apply_verbosity(bool quiet, const std::string& log_level) {
  spdlog::set_level(quiet ? spdlog::level::err : spdlog::level::from_str(log_level));
}

void add_exit_codes_to_help(CLI::App& app) {
  app.footer(kExitCodeHelp);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) add_exit_codes_to_help(*sub);
}

void add_engine_options(CLI::App& cmd, RunOptions& o, bool with_method) {
  engine::Params& p = o.params;
  if (with_method)
    cmd.add_option("--method", o.method, "Repair method: separate (contacts separate, pose kept close, smooth in time) or seed (the paper's, exactly)")
        ->check(CLI::IsMember({"seed", "separate"}))
        ->capture_default_str();
  cmd.add_option("--rho", p.rho, "Sphere radius per meter of bone length")->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--lambda", p.lambda, "Weight of the capsule energy")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd.add_option("--exclude-depth", p.exclude_depth, "Joint pairs this close in the tree are not tested (siblings never are)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd.add_option("--step-size", p.step_size, "Gradient step size eta")->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--steps", p.steps, "Gradient steps per colliding frame")->check(CLI::Range(0, 1000000))->capture_default_str();
  cmd.add_option("--tolerance", p.tolerance, "Meters: deepest remaining penetration that counts as repaired")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd.add_flag("--exclude-rest-overlaps", p.exclude_rest_overlaps,
               "Also skip pairs that already overlap in the rest pose (listed in the statistics)");
  cmd.add_option("--quat-tolerance", p.quat_norm_tolerance,
                 "A frame with |q| further than this from 1 is marked invalid and left untouched")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd.add_flag("--renormalize", p.renormalize, "Normalise finite non-unit quaternions instead of marking the frame invalid");
  cmd.add_option("--margin", p.margin, "Method separate: meters of clearance to aim for")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd.add_option("--prior-weight", p.prior_weight, "Method separate: weight of staying close to the original pose")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd.add_option("--falloff-frames", p.falloff_frames, "Method separate: half-width of the temporal blending window")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
}

void check_output_path(const std::string& output) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_directory(output, error))
    throw io::Error(io::ErrorKind::cannot_create, output + ": is a folder, not a file name for the output");
  const fs::path parent = fs::path(output).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, error))
    throw io::Error(io::ErrorKind::cannot_create, output + ": cannot create the file: folder " + parent.string() +
                                                      " does not exist");
}

void apply_run_options(RunOptions& o) {
  if (!engine::parse_method(o.method, o.params.method)) throw CLI::ValidationError("--method", "unknown method " + o.method);
  apply_verbosity(o.quiet, o.log_level);
}

}  // namespace declash::cli
