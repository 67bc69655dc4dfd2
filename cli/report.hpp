#pragma once
// What a run tells its user: a short table on stdout and a JSON summary file with the headline numbers.

#include <string>

#include "engine/pipeline/run_summary.hpp"

namespace declash::cli {

struct ReportContext {
  std::string command;  // "check" or "repair"
  std::string input;
  std::string output;   // empty for check without --frames-out
};

// The human-readable summary table (frames, colliding before and after, energies, worst pairs, time).
std::string format_summary_table(const engine::RunSummary& summary, const ReportContext& context);

// The JSON summary: frames, clips, colliding_frames_before/after, repaired_frames, energies, seconds,
// frames_per_second, threads, method, every parameter, worst pairs. Written to a temporary and renamed.
std::string format_json_summary(const engine::RunSummary& summary, const ReportContext& context);
// Writes text to path ("-": standard output) through io::write_file_atomically: a temporary beside the
// file (or beside a symlink's target), fsynced, renamed into place, the folder fsynced.
void write_json_output(const std::string& path, const std::string& text);

}  // namespace declash::cli
