#pragma once
// Reads the statistics a check (--frames-out) or repair wrote (README, "File format"): /stats/frames,
// /stats/clips, /stats/pairs and /masks, as plain columns for the HTML report. Every column is checked
// for its class and length (N frames, K clips, P pairs); a missing or mis-shaped one is bad data naming
// the file and the dataset.

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/frame_stats.hpp"
#include "engine/pipeline/motion.hpp"

namespace declash::io {

// Memory for a per-frame column that libhdf5 fills: never zeroed first, and a large one is advised
// MADV_HUGEPAGE, because first-touching fresh 4 KiB pages costs more here than reading the column
// (DESIGN §5: ~12 us per page, ~0.26 us per 4 KiB with huge pages).
void* allocate_column_bytes(std::size_t bytes);
void free_column_bytes(void* p, std::size_t bytes) noexcept;

template <class T>
struct ColumnAllocator {
  using value_type = T;
  ColumnAllocator() = default;
  template <class U>
  ColumnAllocator(const ColumnAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(allocate_column_bytes(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { free_column_bytes(p, n * sizeof(T)); }
  template <class U>
  void construct(U* p) noexcept {  // default-initialised: left as the allocation found it
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const ColumnAllocator<U>&) const noexcept { return true; }
};
template <class T>
using Column = std::vector<T, ColumnAllocator<T>>;

struct FrameStatsColumns {  // [N] each
  Column<float> energy_before, energy_after;            // m^2
  Column<float> penetration_before, penetration_after;  // deepest, m
  Column<float> rotation_change;                        // rad
  Column<std::uint8_t> status;                          // engine::FrameStatus values
};

struct ClipStatsColumns {  // [K] each
  std::vector<std::int64_t> frames, colliding_before, colliding_after;
  std::array<std::vector<std::int64_t>, engine::kFrameStatusCount> status_count;  // by FrameStatus
  std::vector<double> energy_before, energy_after;                               // m^2
  std::vector<float> max_penetration_before, max_penetration_after;              // m
};

struct PairStatsColumns {  // [P] each
  std::vector<std::string> name;
  std::vector<std::uint8_t> capsule;  // 1: bones a, b (child joints); 0: joint spheres a, b
  std::vector<std::int32_t> a, b;
  std::vector<std::int64_t> frames_before, frames_after;
  std::vector<std::string> rest_excluded;
  std::int64_t broadphase_tested = 0, broadphase_culled = 0;
};

struct StoredStats {
  engine::MotionHeader header;  // skeleton and clips; num_frames = N of /stats/frames
  bool has_frames = false;      // false for a check --frames-out file (statistics only)
  FrameStatsColumns frames;
  ClipStatsColumns clips;
  PairStatsColumns pairs;
  std::array<std::vector<std::string>, 3> masks;  // /masks/clean, /masks/repaired, /masks/unresolved
};

// Everything above from the file at path. Throws io::Error (bad_data) naming the dataset when a column
// is missing or has the wrong class or length; missing_input when the file cannot be read.
// frame_columns = false: the per-frame columns are checked (class, length) and their chunk indexes
// walked, but not read (left empty): what the preflight child parses before the report reads them.
StoredStats read_stored_stats(const std::string& path, bool frame_columns = true);

}  // namespace declash::io
