#pragma once
// What a whole run found and changed: the statistics a sink writes after the frames.
// Every field is a deterministic function of the input and parameters (no timings, no thread counts),
// except those under "timing", which sinks must keep out of files that are compared byte for byte.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/batch_engine.hpp"
#include "engine/frame_stats.hpp"
#include "engine/params.hpp"

namespace declash::engine {

struct ClipSummary {
  std::int64_t frames = 0;
  std::int64_t colliding_before = 0;   // frames with E > 0 before repair
  std::int64_t colliding_after = 0;    // frames with E > 0 after repair
  std::array<std::int64_t, kFrameStatusCount> status_count{};  // indexed by FrameStatus
  double energy_before = 0.0;          // sum of per-frame E, m^2
  double energy_after = 0.0;
  float max_penetration_before = 0.0f; // meters
  float max_penetration_after = 0.0f;
  // of the frames colliding before: how many end within 0.1 mm, within 1 mm, and at exactly E = 0
  std::int64_t after_within_0p1mm = 0;
  std::int64_t after_within_1mm = 0;
  std::int64_t after_zero_energy = 0;
};

struct PairSummary {
  std::string name;                    // e.g. "L_Knee ~ R_Knee"
  bool capsule = false;                // false: joint spheres i, j; true: bones m, n (child joints)
  std::int32_t a = 0, b = 0;
  std::int64_t frames_before = 0;      // frames in which the pair penetrates, before repair
  std::int64_t frames_after = 0;
};

struct RunSummary {
  bool repaired = false;               // false for check (detection only)
  Params params;
  std::vector<ClipSummary> clips;      // one per clip, in file order
  std::vector<PairSummary> pairs;      // one per tested pair, sphere pairs first
  std::vector<std::string> rest_excluded_pairs;  // names of pairs dropped by exclude_rest_overlaps
  ClipSummary total;                   // all frames together
  BroadphaseCounters broadphase;
  std::uint64_t input_checksum = 0;    // FNV-1a 64 over the frames and skeleton as read

  // timing: never written into compared files
  double seconds = 0.0;
  int threads = 0;
};

}  // namespace declash::engine
