#include "cli/common_options.hpp"

#include <oneapi/tbb/info.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "cli/exit_codes.hpp"
#include "engine/methods/registry.hpp"
#include "io/error.hpp"

namespace declash::cli {

void add_logging_options(CLI::App& cmd, RunOptions& o) {
  cmd.add_option("--threads", o.threads, "Worker threads; 0 (the default) uses all cores, more than the cores are capped")
      ->capture_default_str();
  cmd.add_option("--batch-frames", o.batch_frames, "Frames per SoA batch (results do not depend on it)")
      ->capture_default_str();
  cmd.add_option("--shard-frames", o.shard_frames,
                 "Frames per pipeline shard, rounded up to the HDF5 chunk (results do not depend on it)")
      ->capture_default_str();
  add_verbosity_options(cmd, o.quiet, o.log_level);
  o.checks.at_least("--threads", o.threads, 0);
  o.checks.within("--batch-frames", o.batch_frames, 1, 65536);
  o.checks.within("--shard-frames", o.shard_frames, std::int64_t{1}, std::int64_t{1} << 30);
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

void add_model_options(CLI::App& cmd, engine::Params& p, FlagChecks& checks) {
  cmd.add_option("--rho", p.rho, "Sphere radius per meter of bone length")->capture_default_str();
  cmd.add_option("--lambda", p.lambda, "Weight of the capsule energy")->capture_default_str();
  cmd.add_option("--exclude-depth", p.exclude_depth, "Joint pairs this close in the tree are not tested (siblings never are)")
      ->capture_default_str();
  cmd.add_flag("--exclude-rest-overlaps", p.exclude_rest_overlaps,
               "Also skip pairs that already overlap in the rest pose (listed in the statistics)");
  cmd.add_option("--quat-tolerance", p.quat_norm_tolerance,
                 "A frame with |q| further than this from 1 is marked invalid and left untouched")
      ->capture_default_str();
  cmd.add_flag("--renormalize", p.renormalize, "Normalise finite non-unit quaternions instead of marking the frame invalid");
  checks.greater_than("--rho", p.rho, 0.0f);
  checks.at_least("--lambda", p.lambda, 0.0f);
  checks.within("--exclude-depth", p.exclude_depth, 1, 1000);
  checks.greater_than("--quat-tolerance", p.quat_norm_tolerance, 0.0f);
}

void add_repair_options(CLI::App& cmd, RunOptions& o, bool for_check) {
  engine::Params& p = o.params;
  // on check these flags are hidden from --help and refused: a check detects, it changes no frame
  const std::string group = for_check ? "" : "Repair";
  auto option = [&](CLI::Option* added) {
    added->group(group);
    if (for_check) o.checks.refuse(added, "does nothing for check, which only detects; it is a parameter of repair");
    return added;
  };
  // the methods and their own flags come from the registry (engine/methods/registry.cpp)
  std::vector<std::string> names;
  std::string help = "Repair method:";
  for (const engine::MethodEntry& m : engine::method_registry()) {
    names.push_back(m.name);
    help += std::string(names.size() == 1 ? " " : "; ") + m.name + " (" + m.help + ")";
  }
  if (!for_check)
    cmd.add_option("--method", o.method, help)->check(CLI::IsMember(names))->capture_default_str();
  option(cmd.add_option("--step-size", p.step_size, "Gradient step size eta")->capture_default_str());
  option(cmd.add_option("--steps", p.steps,
                        "Gradient steps per colliding frame (separate: per descent, one for each "
                        "--max-joint-change level)")
             ->capture_default_str());
  option(cmd.add_option("--tolerance", p.tolerance, "Meters: deepest remaining penetration that counts as repaired")
             ->capture_default_str());
  o.checks.greater_than("--step-size", p.step_size, 0.0f);
  o.checks.within("--steps", p.steps, 0, 1000000);
  o.checks.at_least("--tolerance", p.tolerance, 0.0f);
  // each method's own parameters: with another method they would be ignored, so they are refused
  for (const engine::MethodEntry& m : engine::method_registry()) {
    const std::string name = m.name;
    for (const engine::MethodParam& param : m.params) {
      // a flag of another method is refused first, then its bounds are checked
      CLI::Option* added = param.real != nullptr
                               ? cmd.add_option(param.flag, p.*param.real, param.help)->capture_default_str()
                               : cmd.add_option(param.flag, p.*param.integer, param.help)->capture_default_str();
      option(added);
      if (!for_check)
        o.checks.refuse_because(added, [&o, name] {
          return o.method == name ? std::string()
                                  : "is a parameter of method " + name + "; it does nothing with --method " + o.method;
        });
      const bool bounded = param.high > param.low;
      if (param.real != nullptr) {
        const float& value = p.*param.real;
        if (bounded) o.checks.within(param.flag, value, static_cast<float>(param.low), static_cast<float>(param.high));
        else o.checks.at_least(param.flag, value, static_cast<float>(param.low));
      } else {
        const int& value = p.*param.integer;
        if (bounded) o.checks.within(param.flag, value, static_cast<int>(param.low), static_cast<int>(param.high));
        else o.checks.at_least(param.flag, value, static_cast<int>(param.low));
      }
    }
  }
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

void check_output_folder(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::exists(folder, error) && !fs::is_directory(folder, error))
    throw io::Error(io::ErrorKind::cannot_create, folder + ": is a file, not a folder for the output");
  std::string trimmed = folder;
  while (trimmed.size() > 1 && trimmed.back() == '/') trimmed.pop_back();  // "out/" names the folder "out"
  const fs::path parent = fs::path(trimmed).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, error))
    throw io::Error(io::ErrorKind::cannot_create, folder + ": cannot create the folder: folder " + parent.string() +
                                                      " does not exist");
}

int usable_threads(int requested) {
  // the cores this process may run on (its affinity mask), as TBB counts them
  const int cores = std::max(1, tbb::info::default_concurrency());
  if (requested <= 0) return cores;
  // the determinism tests run more threads than this machine has cores, on purpose
  const char* oversubscribe = std::getenv("DECLASH_ALLOW_OVERSUBSCRIPTION");
  if (oversubscribe != nullptr && std::string(oversubscribe) == "1") return requested;
  if (requested > cores)
    spdlog::warn("--threads {} is more than the {} cores this process can use; using {}", requested, cores, cores);
  return std::min(requested, cores);
}

void apply_run_options(RunOptions& o) {
  o.checks.run();
  if (!engine::parse_method(o.method, o.params.method)) throw CLI::ValidationError("--method", "unknown method " + o.method);
  apply_verbosity(o.quiet, o.log_level);
  o.threads = usable_threads(o.threads);
}

}  // namespace declash::cli
