#pragma once
// The order of quaternion components in a file. The engine always works in (w, x, y, z); io/ permutes.

#include <optional>
#include <string>

namespace declash::io {

enum class QuatOrder { xyzw, wxyz };

inline const char* quat_order_name(QuatOrder o) { return o == QuatOrder::xyzw ? "xyzw" : "wxyz"; }

inline std::optional<QuatOrder> parse_quat_order(const std::string& text) {
  if (text == "xyzw") return QuatOrder::xyzw;
  if (text == "wxyz") return QuatOrder::wxyz;
  return std::nullopt;
}

}  // namespace declash::io
