#include "report/envelope.hpp"

#include <algorithm>

namespace declash::report {
namespace {

// the split shared by both functions: bucket b starts at b n / B (exact in integers)
std::int64_t bucket_start(std::int64_t b, std::int64_t n, std::int64_t count) { return b * n / count; }

}  // namespace

std::vector<EnvelopeBucket> min_max_envelope(std::span<const float> values, int buckets) {
  const auto n = static_cast<std::int64_t>(values.size());
  const std::int64_t count = std::min<std::int64_t>(n, buckets);
  std::vector<EnvelopeBucket> out(static_cast<std::size_t>(count));
  for (std::int64_t b = 0; b < count; ++b) {
    EnvelopeBucket& e = out[static_cast<std::size_t>(b)];
    e.first = bucket_start(b, n, count);
    e.end = bucket_start(b + 1, n, count);
    e.min = e.max = values[static_cast<std::size_t>(e.first)];
    for (std::int64_t f = e.first + 1; f < e.end; ++f) {
      e.min = std::min(e.min, values[static_cast<std::size_t>(f)]);
      e.max = std::max(e.max, values[static_cast<std::size_t>(f)]);
    }
  }
  return out;
}

std::vector<std::uint8_t> status_masks(std::span<const std::uint8_t> status, int buckets) {
  const auto n = static_cast<std::int64_t>(status.size());
  const std::int64_t count = std::min<std::int64_t>(n, buckets);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(count), 0);
  for (std::int64_t b = 0; b < count; ++b)
    for (std::int64_t f = bucket_start(b, n, count); f < bucket_start(b + 1, n, count); ++f)
      out[static_cast<std::size_t>(b)] |= static_cast<std::uint8_t>(1u << (status[static_cast<std::size_t>(f)] & 7u));
  return out;
}

}  // namespace declash::report
