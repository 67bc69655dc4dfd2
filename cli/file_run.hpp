#pragma once
// One check or repair of an HDF5 file, from the output-path checks to the committed output: what
// `declash check` and `declash repair` run once their flags are parsed, and what the Python module's
// check_file / repair_file run, so that both write the same bytes.

#include <cstdint>
#include <functional>
#include <string>

#include "cli/common_options.hpp"
#include "cli/model_options.hpp"
#include "cli/part_option.hpp"
#include "engine/pipeline/run_summary.hpp"

namespace declash::cli {

struct FileRun {
  bool repair = false;
  std::string input;
  std::string output;  // repair: the repaired file (required); check: --frames-out, or empty
  std::string report;  // --report: the HTML page, made after the output is committed (cli/run_report.hpp)
  std::string json;    // the JSON summary's path, checked against the others here, written by the caller
  bool force = false;  // replace existing outputs
  RunOptions run;      // after apply_run_options
  ModelOptions model;  // --shapes and the pair rules
  // (frames done, frames total), from the pipeline's writer stage, in order; also once with (0, total)
  std::function<void(std::int64_t, std::int64_t)> progress;
  // frames just computed, from the worker threads, concurrently (see engine::PipelineOptions)
  std::function<void(std::int64_t)> frames_computed;
  // --part: this run computes one part of a split run and writes a part file (io/hdf5_parts.hpp)
  PartChoice part;
};

// Checks every output path against the inputs and each other, preflights the input (io/hdf5_preflight.hpp),
// runs the pipeline, commits the output (when there is one) and then writes the report page (when asked). Throws io::Error on bad input or a failed
// write (nothing is left under the output's name), or whatever a callback throws (the run is cancelled).
engine::RunSummary run_file(const FileRun& request);

}  // namespace declash::cli
