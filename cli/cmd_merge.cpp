// declash merge PARTS... -o OUT: the part files of a split check or repair joined into the one-machine
// file (cli/merge_parts.hpp).

#include <cstdio>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/merge_parts.hpp"
#include "cli/output_paths.hpp"
#include "cli/progress.hpp"
#include "cli/report.hpp"

namespace declash::cli {
namespace {

struct MergeOptions {
  std::vector<std::string> parts;
  std::string output;
  std::string json;
  bool force = false;
  bool quiet = false;
  std::string log_level = "info";
};

void run(MergeOptions& o) {
  apply_verbosity(o.quiet, o.log_level);
  Progress progress("merge", o.quiet);
  MergeRequest request;
  request.parts = o.parts;
  request.output = o.output;
  request.json = o.json;
  request.force = o.force;
  request.progress = [&](std::int64_t done, std::int64_t total) { progress.update(done, total); };
  const MergeResult result = merge_parts(request);
  progress.finish();
  const ReportContext context{result.command, result.input_file, o.output};
  if (!o.json.empty()) write_json_output(o.json, format_json_summary(result.summary, context));
  if (!o.quiet) std::fputs(format_summary_table(result.summary, context).c_str(), is_standard_output(o.json) ? stderr : stdout);
}

}  // namespace

void add_merge_command(CLI::App& app) {
  auto options = std::make_shared<MergeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "Join the part files of a split check or repair (--part K/N) into the file one machine would write");
  cmd->add_option("parts", options->parts, "Part files, every part of one split, in any order")->required();
  cmd->add_option("-o,--output", options->output, "The merged file (written to a temporary, renamed when complete)")
      ->required();
  cmd->add_option("--json", options->json, "Also write the JSON summary here (-: to standard output)");
  add_force_flag(*cmd, options->force);
  add_verbosity_options(*cmd, options->quiet, options->log_level);
  cmd->callback([options] { run(*options); });
}

}  // namespace declash::cli
