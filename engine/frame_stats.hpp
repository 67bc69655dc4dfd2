#pragma once
// Per-frame results of detection and repair, as the statistics need them.

#include <cstdint>

namespace declash::engine {

// Stored in /stats/frames/status; the names are written as an attribute, so keep values stable.
enum class FrameStatus : std::uint8_t {
  clean = 0,      // E = 0 before repair: the frame is returned bit-identical (normalised with --renormalize)
  repaired = 1,   // deepest remaining penetration <= tolerance
  reduced = 2,    // E fell, but not under the tolerance
  unchanged = 3,  // E did not fall
  invalid = 4,    // NaN, infinite, zero or non-unit quaternions: passed through untouched
  smoothed = 5,   // clean, moved by the temporal falloff of a nearby repair (method separate), and still E = 0
};
inline constexpr int kFrameStatusCount = 6;
const char* status_name(FrameStatus s);

struct EnergyParts {
  float sphere = 0.0f;       // sum of squared sphere penetrations, m^2
  float capsule = 0.0f;      // sum of squared capsule penetrations, m^2 (before lambda)
  float total = 0.0f;        // sphere + lambda * capsule
  float penetration = 0.0f;  // deepest single penetration, meters (0 when clean)
};

// True for the statuses whose written pose differs from the input (repaired, reduced, smoothed); clean,
// unchanged and invalid frames keep their input bits.
bool pose_moved(FrameStatus status);

struct FrameStats;
// True when a frame's status says what its energies say: clean and smoothed have E = 0 before and
// after; a frame colliding before is repaired iff its deepest penetration after is within tolerance,
// else reduced iff E fell, else unchanged; invalid has no energies.
bool status_agrees(const FrameStats& s, float tolerance);

struct FrameStats {
  EnergyParts before;
  EnergyParts after;
  std::int32_t steps = 0;    // gradient steps taken
  float rotation_change = 0.0f;  // radians: largest change of any joint's local rotation (0 if untouched)
  FrameStatus status = FrameStatus::clean;
};

}  // namespace declash::engine
