#pragma once
// Gathers a ReportModel from a check --frames-out or repair output and, optionally, the original input
// (for the poses before repair and the jitter a repair added). Reads /stats, /masks and /provenance
// through io/, a few sampled frames through io::Hdf5Reader, and poses them with the engine's scalar FK.

#include <string>

#include "report/report_model.hpp"

namespace declash::report {

struct GatherOptions {
  std::string file;          // the check or repair output
  std::string original;      // the input it was made from, or empty
  int deepest_frames = 12;   // stick-figure frames (fewer when fewer frames collide)
  int timeline_buckets = 240;
  int jitter_samples = 48;   // changed stretches whose jitter is measured (evenly spread over all of them)
};

// Throws io::Error naming the file and dataset when a file is not a declash output or does not match
// the original (frames, joints, clips).
ReportModel gather_report(const GatherOptions& options);

}  // namespace declash::report
