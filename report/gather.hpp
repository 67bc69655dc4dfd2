#pragma once
// Gathers a ReportModel from a check --frames-out or repair output and, optionally, the original input
// (for the poses before repair and the jitter a repair added). Reads /stats, /masks and /provenance
// through io/, a few sampled frames through io::Hdf5Reader, and poses them with the engine's scalar FK.

#include <string>

#include "report/report_model.hpp"

namespace declash::report {

struct FramePass;

}  // namespace declash::report
namespace declash::io {
class Hdf5Reader;
}  // namespace declash::io
namespace declash::report {

struct GatherOptions {
  std::string file;          // the check or repair output
  std::string original;      // the input it was made from, or empty
  int deepest_frames = 12;   // stick-figure frames (fewer when fewer frames collide)
  int timeline_buckets = 240;
  int jitter_samples = 48;   // changed stretches whose jitter is measured (evenly spread over all of them)
  // the per-frame columns' pass, when the run that wrote the file built it as it wrote (moved from; built
  // with timeline_buckets): then no per-frame column is read
  FramePass* frame_pass = nullptr;
  // the original, already open (the run's own input reader), instead of opening `original` again
  io::Hdf5Reader* original_reader = nullptr;
};

// Throws io::Error naming the file and dataset when a file is not a declash output or does not match
// the original (frames, joints, clips).
ReportModel gather_report(const GatherOptions& options);

}  // namespace declash::report
