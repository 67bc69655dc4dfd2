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

const char* method_name(Method m) {
  switch (m) {
    case Method::seed: return "seed";
    case Method::separate: return "separate";
  }
  return "unknown";
}

bool parse_method(const std::string& text, Method& out) {
  if (text == "seed") { out = Method::seed; return true; }
  if (text == "separate") { out = Method::separate; return true; }
  return false;
}

}  // namespace declash::engine
