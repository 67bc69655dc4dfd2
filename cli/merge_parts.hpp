#pragma once
// declash merge: the part files of a split check or repair (`--part K/N`) joined into the file the run
// on one machine writes, byte for byte. The parts are checked first (complete, disjoint, contiguous, from
// the same input, the same parameters and the same binary's format); any fault is bad data (exit 65)
// naming the part files, and nothing is written. Frames and per-frame statistics are copied in the whole
// run's shard order through the same writer; per-clip and run statistics are recomputed from the
// per-frame values in frame order, pair and broadphase counts summed, the input checksum rebuilt from the
// parts' frame hashes (engine/pipeline/input_checksum.hpp).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/pipeline/run_summary.hpp"

namespace declash::cli {

struct MergeRequest {
  std::vector<std::string> parts;  // in any order
  std::string output;
  std::string json;                // checked against the others here, written by the caller
  bool force = false;
  std::function<void(std::int64_t, std::int64_t)> progress;  // (frames done, frames total)
};

struct MergeResult {
  engine::RunSummary summary;
  std::string command;     // "check" or "repair": what the parts ran
  std::string input_file;  // the input's file name, as the parts recorded it
};

MergeResult merge_parts(const MergeRequest& request);

}  // namespace declash::cli
