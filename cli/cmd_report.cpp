// declash report FILE.h5 -o report.html [--original IN.h5]: one self-contained HTML page of what a check
// or repair found and changed (report/): headline numbers, the clip table, timelines, pairs, the body,
// the deepest frames before and after, and how much the motion changed.

#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/output_paths.hpp"
#include "io/atomic_file.hpp"
#include "io/hdf5_preflight.hpp"
#include "report/gather.hpp"
#include "report/html_page.hpp"

namespace declash::cli {
namespace {

struct ReportOptions {
  report::GatherOptions gather;
  std::string output;
  bool force = false;
  bool quiet = false;
  std::string log_level = "info";
};

void run(const ReportOptions& o) {
  apply_verbosity(o.quiet, o.log_level);
  OutputPaths paths(o.force);
  paths.add_input(o.gather.file, "the statistics file (the positional argument)");
  if (!o.gather.original.empty()) paths.add_input(o.gather.original, "--original");
  paths.add_output(o.output, "-o");
  paths.check();
  // both inputs in one preflight child: one fork and one libhdf5 start
  std::vector<io::PreflightInput> inputs{{o.gather.file, io::PreflightScope::statistics}};
  if (!o.gather.original.empty()) inputs.push_back({o.gather.original, io::PreflightScope::reader});
  io::preflight_hdf5_inputs(inputs);
  const report::ReportModel model = report::gather_report(o.gather);
  for (const std::string& note : model.notes) spdlog::info("{}", note);
  const std::string page = report::render_report_html(model);
  io::write_file_atomically(o.output, page);
  spdlog::info("wrote {} ({} bytes)", o.output, page.size());
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto options = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand("report", "Write an HTML report of a check --frames-out or repair output");
  cmd->add_option("file", options->gather.file, "A repair output, or a check --frames-out statistics file")->required();
  cmd->add_option("-o,--output", options->output, "The HTML page to write")->required();
  cmd->add_option("--original", options->gather.original,
                  "The input the file was made from: poses before repair, each clip's worst pair, jitter added");
  cmd->add_option("--deepest-frames", options->gather.deepest_frames, "How many of the deepest frames to draw")
      ->check(CLI::Range(1, 200));
  add_force_flag(*cmd, options->force);
  add_verbosity_options(*cmd, options->quiet, options->log_level);
  cmd->callback([options] { run(*options); });
}

}  // namespace declash::cli
