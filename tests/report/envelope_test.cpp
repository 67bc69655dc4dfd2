// report/envelope.hpp against a brute force: every frame lands in exactly one bucket, and each bucket's
// min and max (and status mask) are those of its frames.
#include "report/envelope.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace declash::report {
namespace {

TEST(Envelope, BucketsPartitionTheFramesAndKeepEachExtreme) {
  std::mt19937 rng(17);
  for (const int n : {1, 2, 7, 239, 240, 241, 1000, 4801}) {
    for (const int buckets : {1, 3, 240}) {
      SCOPED_TRACE(testing::Message() << "n " << n << ", buckets " << buckets);
      std::vector<float> values(static_cast<std::size_t>(n));
      std::vector<std::uint8_t> status(values.size());
      for (std::size_t i = 0; i < values.size(); ++i) {
        values[i] = std::uniform_real_distribution<float>(0.0f, 1.0f)(rng);
        status[i] = static_cast<std::uint8_t>(rng() % 6);
      }
      values[values.size() / 2] = 5.0f;  // a one-frame spike must survive any downsampling
      const std::vector<EnvelopeBucket> e = min_max_envelope(values, buckets);
      const std::vector<std::uint8_t> masks = status_masks(status, buckets);
      ASSERT_EQ(e.size(), static_cast<std::size_t>(std::min(n, buckets)));
      ASSERT_EQ(masks.size(), e.size());
      std::int64_t next = 0;
      float top = 0.0f;
      for (std::size_t b = 0; b < e.size(); ++b) {
        EXPECT_EQ(e[b].first, next);
        ASSERT_GT(e[b].end, e[b].first);
        float lo = values[static_cast<std::size_t>(e[b].first)], hi = lo;
        std::uint8_t mask = 0;
        for (std::int64_t f = e[b].first; f < e[b].end; ++f) {
          lo = std::min(lo, values[static_cast<std::size_t>(f)]);
          hi = std::max(hi, values[static_cast<std::size_t>(f)]);
          mask = static_cast<std::uint8_t>(mask | (1u << status[static_cast<std::size_t>(f)]));
        }
        EXPECT_EQ(e[b].min, lo);
        EXPECT_EQ(e[b].max, hi);
        EXPECT_EQ(masks[b], mask);
        top = std::max(top, e[b].max);
        next = e[b].end;
      }
      EXPECT_EQ(next, n);
      EXPECT_EQ(top, 5.0f);
    }
  }
}

// the streamed builders, fed pieces of random length (one frame to a whole clip), give the same buckets
TEST(Envelope, BuildersFedInPiecesEqualTheWholeSeries) {
  std::mt19937 rng(23);
  for (const int n : {1, 2, 239, 240, 241, 4801, 70000}) {
    for (const int buckets : {1, 3, 240}) {
      SCOPED_TRACE(testing::Message() << "n " << n << ", buckets " << buckets);
      std::vector<float> values(static_cast<std::size_t>(n));
      std::vector<std::uint8_t> status(values.size());
      for (std::size_t i = 0; i < values.size(); ++i) {
        values[i] = std::uniform_real_distribution<float>(-1.0f, 1.0f)(rng);
        status[i] = static_cast<std::uint8_t>(rng() % 6);
      }
      EnvelopeBuilder envelope(n, buckets);
      StatusMaskBuilder masks(n, buckets);
      for (std::size_t at = 0; at < values.size();) {
        const std::size_t piece = std::min<std::size_t>(values.size() - at, 1 + rng() % 5000);
        envelope.add(std::span<const float>(values.data() + at, piece));
        masks.add(std::span<const std::uint8_t>(status.data() + at, piece));
        at += piece;
      }
      const std::vector<EnvelopeBucket> whole = min_max_envelope(values, buckets);
      ASSERT_EQ(envelope.envelope().size(), whole.size());
      for (std::size_t b = 0; b < whole.size(); ++b) {
        EXPECT_EQ(envelope.envelope()[b].first, whole[b].first);
        EXPECT_EQ(envelope.envelope()[b].end, whole[b].end);
        EXPECT_EQ(envelope.envelope()[b].min, whole[b].min);
        EXPECT_EQ(envelope.envelope()[b].max, whole[b].max);
      }
      EXPECT_EQ(masks.masks(), status_masks(status, buckets));
    }
  }
}

}  // namespace
}  // namespace declash::report
