#pragma once
// Min/max envelopes of per-frame series for timelines: a clip of n frames drawn in `buckets` columns
// keeps, per column, the smallest and largest value of its frames and which statuses occur there, so a
// one-frame spike survives any downsampling (a plain subsample would drop it).

#include <cstdint>
#include <span>
#include <vector>

namespace declash::report {

struct EnvelopeBucket {
  std::int64_t first = 0;  // frames [first, end) of the clip, relative to its start
  std::int64_t end = 0;
  float min = 0.0f;
  float max = 0.0f;
};

// Bucket b covers frames [b n / B, (b + 1) n / B) with B = min(n, buckets): one frame per bucket when
// the clip is short enough. Precondition: buckets > 0.
std::vector<EnvelopeBucket> min_max_envelope(std::span<const float> values, int buckets);

// For each bucket of the same split, a bit mask of the status values (bit s for status s) of its frames.
std::vector<std::uint8_t> status_masks(std::span<const std::uint8_t> status, int buckets);

// The same two, fed a clip's frames in order in pieces of any length (the report streams its columns):
// after all n frames, envelope() and masks() equal the functions above on the whole series.
class EnvelopeBuilder {
 public:
  EnvelopeBuilder(std::int64_t n, int buckets);
  void add(std::span<const float> values);  // the next values.size() frames
  const std::vector<EnvelopeBucket>& envelope() const { return out_; }

 private:
  std::int64_t next_ = 0;    // frames added so far
  std::size_t bucket_ = 0;   // the bucket frame next_ falls in
  std::vector<EnvelopeBucket> out_;
};

class StatusMaskBuilder {
 public:
  StatusMaskBuilder(std::int64_t n, int buckets);
  void add(std::span<const std::uint8_t> status);
  const std::vector<std::uint8_t>& masks() const { return out_; }

 private:
  std::int64_t n_, count_, next_ = 0, bucket_ = 0, bucket_end_ = 0;
  std::vector<std::uint8_t> out_;
};

}  // namespace declash::report
