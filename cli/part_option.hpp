#pragma once
// `--part K/N`, `--part auto` and `--part auto/N` of check and repair: which part of a split run this
// process computes (engine/pipeline/part_range.hpp). `auto` reads the scheduler's environment:
//   Slurm job arrays   SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_COUNT, or SLURM_ARRAY_TASK_MIN/_MAX
//                      (index = ID - MIN; without MIN, IDs run from 0)
//   Kubernetes         JOB_COMPLETION_INDEX (0-based) of an Indexed Job, with the count given as auto/N
// A count given as auto/N must agree with Slurm's. Bad text or environment is a usage error (exit 64).

#include <functional>
#include <string>

namespace declash::cli {

struct PartChoice {
  int index = -1;   // 0-based
  int count = 0;    // 0: no --part (the whole input)
  std::string from; // where it came from, for messages: "--part 2/7", "SLURM_ARRAY_TASK_ID=1 ..."
  bool given() const { return count > 0; }
  std::string label() const { return std::to_string(index + 1) + "/" + std::to_string(count); }  // "K/N"
};

using EnvLookup = std::function<const char*(const char*)>;

// Parses the flag's text (empty: no part). Throws CLI::ValidationError naming --part and the variable.
PartChoice parse_part(const std::string& text, const EnvLookup& env);
PartChoice parse_part(const std::string& text);  // with the process environment

}  // namespace declash::cli
