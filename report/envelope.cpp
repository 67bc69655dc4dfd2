#include "report/envelope.hpp"

#include <algorithm>

namespace declash::report {
namespace {

// the split shared by both builders: bucket b starts at b n / B (exact in integers)
std::int64_t bucket_start(std::int64_t b, std::int64_t n, std::int64_t count) { return b * n / count; }

}  // namespace

EnvelopeBuilder::EnvelopeBuilder(std::int64_t n, int buckets) {
  const std::int64_t count = std::min<std::int64_t>(n, buckets);
  out_.resize(static_cast<std::size_t>(std::max<std::int64_t>(count, 0)));
  for (std::int64_t b = 0; b < count; ++b) {
    out_[static_cast<std::size_t>(b)].first = bucket_start(b, n, count);
    out_[static_cast<std::size_t>(b)].end = bucket_start(b + 1, n, count);
  }
}

void EnvelopeBuilder::add(std::span<const float> values) {
  for (const float v : values) {
    while (out_[bucket_].end <= next_) ++bucket_;  // every bucket holds at least one frame
    EnvelopeBucket& e = out_[bucket_];
    if (next_ == e.first) {
      e.min = e.max = v;
    } else {
      e.min = std::min(e.min, v);
      e.max = std::max(e.max, v);
    }
    ++next_;
  }
}

StatusMaskBuilder::StatusMaskBuilder(std::int64_t n, int buckets)
    : n_(n), count_(std::min<std::int64_t>(n, buckets)),
      out_(static_cast<std::size_t>(std::max<std::int64_t>(count_, 0)), 0) {
  if (count_ > 0) bucket_end_ = bucket_start(1, n_, count_);
}

void StatusMaskBuilder::add(std::span<const std::uint8_t> status) {
  for (const std::uint8_t s : status) {
    while (next_ >= bucket_end_) bucket_end_ = bucket_start(++bucket_ + 1, n_, count_);
    out_[static_cast<std::size_t>(bucket_)] |= static_cast<std::uint8_t>(1u << (s & 7u));
    ++next_;
  }
}

std::vector<EnvelopeBucket> min_max_envelope(std::span<const float> values, int buckets) {
  EnvelopeBuilder builder(static_cast<std::int64_t>(values.size()), buckets);
  builder.add(values);
  return builder.envelope();
}

std::vector<std::uint8_t> status_masks(std::span<const std::uint8_t> status, int buckets) {
  StatusMaskBuilder builder(static_cast<std::int64_t>(status.size()), buckets);
  builder.add(status);
  return builder.masks();
}

}  // namespace declash::report
