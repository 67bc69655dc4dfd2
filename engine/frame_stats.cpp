#include "engine/frame_stats.hpp"

#include "engine/params.hpp"

namespace declash::engine {

const char* status_name(FrameStatus s) {
  switch (s) {
    case FrameStatus::clean: return "clean";
    case FrameStatus::repaired: return "repaired";
    case FrameStatus::reduced: return "reduced";
    case FrameStatus::unchanged: return "unchanged";
    case FrameStatus::invalid: return "invalid";
    case FrameStatus::smoothed: return "smoothed";
  }
  return "unknown";
}

bool pose_moved(FrameStatus status) {
  return status == FrameStatus::repaired || status == FrameStatus::reduced || status == FrameStatus::smoothed;
}

bool status_agrees(const FrameStats& s, float tolerance) {
  const bool colliding = s.before.total > 0.0f;
  const bool within = s.after.penetration <= tolerance;
  const bool fell = s.after.total < s.before.total;
  switch (s.status) {
    case FrameStatus::clean:
    case FrameStatus::smoothed: return !colliding && s.after.total == 0.0f;
    case FrameStatus::repaired: return colliding && within;
    case FrameStatus::reduced: return colliding && !within && fell;
    case FrameStatus::unchanged: return colliding && !within && !fell;
    case FrameStatus::invalid: return true;
  }
  return false;
}

// method_name and parse_method: engine/methods/registry.cpp

}  // namespace declash::engine
