#include "engine/batch_engine.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <random>

#include "tests/engine/batch_fixtures.hpp"

// a counting global operator new (Pinocchio's test_crba_malloc): counts only while armed
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

// GCC pairs the replaced new with free() and warns; the pairing is exactly what a replacement does
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace declash::engine {
namespace {

using fixtures::Quat;

struct Corpus {
  Skeleton skel;
  std::vector<float> rotations;  // [n][J][4]
  int frames = 0;
};

Corpus make_corpus(const Skeleton& skel, unsigned seed, int frames) {
  std::mt19937 rng(seed);
  Corpus c{skel, fixtures::to_wxyz(fixtures::mixed_frames(skel, Params{}, rng, frames)), frames};
  return c;
}

struct RunResult {
  std::vector<float> rotations;
  std::vector<FrameStats> stats;
  std::vector<std::int64_t> hits_before, hits_after;
  BroadphaseCounters counters;
};

RunResult run_repair(const Corpus& c, const Params& params, int batch, Isa isa = Isa::baseline, bool broadphase = true) {
  BatchEngine engine(params, c.skel.num_joints, batch, isa);
  engine.set_broadphase_enabled(broadphase);
  RunResult r{c.rotations, std::vector<FrameStats>(static_cast<std::size_t>(c.frames)),
              std::vector<std::int64_t>(static_cast<std::size_t>(c.skel.num_pairs()), 0),
              std::vector<std::int64_t>(static_cast<std::size_t>(c.skel.num_pairs()), 0), {}};
  engine.repair(c.skel, r.rotations, r.stats, r.hits_before, r.hits_after);
  r.counters = engine.broadphase_counters();
  return r;
}

RunResult run_check(const Corpus& c, const Params& params, int batch, Isa isa = Isa::baseline, bool broadphase = true) {
  BatchEngine engine(params, c.skel.num_joints, batch, isa);
  engine.set_broadphase_enabled(broadphase);
  RunResult r{c.rotations, std::vector<FrameStats>(static_cast<std::size_t>(c.frames)),
              std::vector<std::int64_t>(static_cast<std::size_t>(c.skel.num_pairs()), 0), {}, {}};
  engine.check(c.skel, c.rotations, r.stats, r.hits_before);
  r.counters = engine.broadphase_counters();
  return r;
}

void expect_identical(const RunResult& a, const RunResult& b, const char* what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(fixtures::bytes_of(a.rotations), fixtures::bytes_of(b.rotations));
  EXPECT_EQ(fixtures::stats_bytes(a.stats), fixtures::stats_bytes(b.stats));
  EXPECT_EQ(a.hits_before, b.hits_before);
  EXPECT_EQ(a.hits_after, b.hits_after);
}

Params quick_params() {
  Params p;
  p.steps = 30;  // enough to move every lane through many masked steps, quick under ASan
  return p;
}

TEST(BatchEngine, ResultsIndependentOfBatchSize) {
  const unsigned seed = 601;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Corpus c = make_corpus(fixtures::smpl24(), seed, 300);
  const RunResult one = run_repair(c, quick_params(), 1);
  for (int batch : {7, 64, 256}) {
    SCOPED_TRACE("batch " + std::to_string(batch));
    expect_identical(one, run_repair(c, quick_params(), batch), "repair");
  }
  const RunResult check_one = run_check(c, quick_params(), 1);
  for (int batch : {7, 64, 256}) expect_identical(check_one, run_check(c, quick_params(), batch), "check");
  // pair-frame counters count valid frames, not lanes or chunks: the same for every batch size
  const RunResult check_64 = run_check(c, quick_params(), 64);
  EXPECT_EQ(check_one.counters.tested, check_64.counters.tested);
  EXPECT_EQ(check_one.counters.culled, check_64.counters.culled);
}

TEST(BatchEngine, IsaVariantsAgreeBitForBit) {
  if (!cpu_has_avx2()) GTEST_SKIP() << "this CPU has no AVX2+FMA: only the baseline variant can run";
  for (const Skeleton& skel : {fixtures::smpl24(), fixtures::robot()}) {
    const unsigned seed = 602;
    SCOPED_TRACE("seed " + std::to_string(seed) + " joints " + std::to_string(skel.num_joints));
    const Corpus c = make_corpus(skel, seed, 160);
    const RunResult base = run_repair(c, quick_params(), 64, Isa::baseline);
    const RunResult avx2 = run_repair(c, quick_params(), 64, Isa::avx2);
    expect_identical(base, avx2, "repair");
    // and the repair really changed something, so equality is not trivial
    EXPECT_NE(fixtures::bytes_of(base.rotations), fixtures::bytes_of(c.rotations));
  }
  EXPECT_STREQ(BatchEngine(Params{}, 24, 16, Isa::avx2).isa_name(), "avx2");
  EXPECT_STREQ(BatchEngine(Params{}, 24, 16, Isa::baseline).isa_name(), "baseline");
}

TEST(BatchEngine, BroadphaseNeverChangesResults) {
  for (const Skeleton& skel : {fixtures::smpl24(), fixtures::robot()}) {
    const unsigned seed = 603;
    SCOPED_TRACE("seed " + std::to_string(seed) + " joints " + std::to_string(skel.num_joints));
    const Corpus c = make_corpus(skel, seed, 160);
    const RunResult culled = run_repair(c, quick_params(), 64, Isa::baseline, true);
    const RunResult all = run_repair(c, quick_params(), 64, Isa::baseline, false);
    expect_identical(culled, all, "repair");
    expect_identical(run_check(c, quick_params(), 64, Isa::baseline, true),
                     run_check(c, quick_params(), 64, Isa::baseline, false), "check");
    // the broadphase does cull, and without it nothing is culled
    EXPECT_GT(culled.counters.culled, 0);
    EXPECT_EQ(all.counters.culled, 0);
    EXPECT_EQ(culled.counters.tested + culled.counters.culled, all.counters.tested);
  }
}

TEST(BatchEngine, CleanFramesAreBitIdentical) {
  const unsigned seed = 604;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Corpus c = make_corpus(fixtures::smpl24(), seed, 200);
  const RunResult r = run_repair(c, quick_params(), 64);
  const std::size_t frame = static_cast<std::size_t>(c.skel.num_joints) * 4;
  int clean = 0, changed = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(c.frames); ++f) {
    const bool same = std::memcmp(r.rotations.data() + f * frame, c.rotations.data() + f * frame, frame * sizeof(float)) == 0;
    if (r.stats[f].status == FrameStatus::clean) {
      ++clean;
      EXPECT_TRUE(same) << "frame " << f;
      EXPECT_EQ(r.stats[f].before.total, 0.0f);
      EXPECT_EQ(r.stats[f].steps, 0);
    } else {
      changed += same ? 0 : 1;
    }
  }
  EXPECT_GT(clean, 10);
  EXPECT_GT(changed, 10);
}

TEST(BatchEngine, InvalidFramesPassThroughUntouched) {
  const unsigned seed = 605;
  SCOPED_TRACE("seed " + std::to_string(seed));
  Corpus c = make_corpus(fixtures::smpl24(), seed, 40);
  const std::size_t frame = static_cast<std::size_t>(c.skel.num_joints) * 4;
  // colliding frames made invalid in every way, plus a NaN payload to check bits are kept
  const float nan_payload = std::bit_cast<float>(0x7fc01234u);
  c.rotations[1 * frame + 9] = std::numeric_limits<float>::quiet_NaN();
  c.rotations[2 * frame + 4 * 20] = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 4; ++k) c.rotations[5 * frame + 4 * 6 + k] = 0.0f;
  for (int k = 0; k < 4; ++k) c.rotations[6 * frame + 4 * 3 + k] *= 1.1f;
  c.rotations[9 * frame + 2] = nan_payload;
  const std::size_t invalid[] = {1, 2, 5, 6, 9};
  const RunResult r = run_repair(c, quick_params(), 16);
  const RunResult clean_copy = [&] {
    Corpus d = c;
    return run_repair(d, quick_params(), 16);
  }();
  for (std::size_t f : invalid) {
    EXPECT_EQ(r.stats[f].status, FrameStatus::invalid) << "frame " << f;
    EXPECT_EQ(r.stats[f].before.total, 0.0f);
    EXPECT_EQ(std::memcmp(r.rotations.data() + f * frame, c.rotations.data() + f * frame, frame * sizeof(float)), 0)
        << "frame " << f;
  }
  // nothing of the invalid frames leaks into their neighbours: the other frames match a corpus
  // where the invalid frames are replaced by valid ones
  Corpus replaced = c;
  for (std::size_t f : invalid)
    for (std::size_t j = 0; j < static_cast<std::size_t>(c.skel.num_joints); ++j)
      for (std::size_t k = 0; k < 4; ++k) replaced.rotations[f * frame + 4 * j + k] = k == 0 ? 1.0f : 0.0f;
  const RunResult other = run_repair(replaced, quick_params(), 16);
  for (std::size_t f = 0; f < static_cast<std::size_t>(c.frames); ++f) {
    if (std::find(std::begin(invalid), std::end(invalid), f) != std::end(invalid)) continue;
    EXPECT_EQ(std::memcmp(r.rotations.data() + f * frame, other.rotations.data() + f * frame, frame * sizeof(float)), 0);
    EXPECT_EQ(r.stats[f].after.total, other.stats[f].after.total);
  }
  EXPECT_EQ(fixtures::bytes_of(r.rotations), fixtures::bytes_of(clean_copy.rotations));
}

TEST(BatchEngine, RenormalizedCleanFramesAreWrittenNormalised) {
  const Skeleton skel = fixtures::smpl24();
  std::vector<Quat<float>> rest(static_cast<std::size_t>(skel.num_joints), Quat<float>::Identity());
  rest[4] = Quat<float>(0.9f, 0.1f, 0.0f, 0.0f);  // |q| = 0.9055, outside the tolerance
  Corpus c{skel, fixtures::to_wxyz({rest}), 1};
  Params params = quick_params();
  params.renormalize = true;
  RunResult r = run_repair(c, params, 4);
  ASSERT_EQ(r.stats[0].status, FrameStatus::clean);
  const float* q = r.rotations.data() + 16;
  EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0f, 1e-6f);
  params.renormalize = false;
  r = run_repair(c, params, 4);
  EXPECT_EQ(r.stats[0].status, FrameStatus::invalid);
  EXPECT_EQ(fixtures::bytes_of(r.rotations), fixtures::bytes_of(c.rotations));
}

TEST(BatchEngine, CheckReportsWhatRepairReportsBefore) {
  const unsigned seed = 606;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Corpus c = make_corpus(fixtures::robot(), seed, 100);
  const RunResult checked = run_check(c, quick_params(), 32);
  const RunResult repaired = run_repair(c, quick_params(), 32);
  EXPECT_EQ(checked.hits_before, repaired.hits_before);
  for (std::size_t f = 0; f < static_cast<std::size_t>(c.frames); ++f) {
    EXPECT_EQ(checked.stats[f].before.total, repaired.stats[f].before.total);
    EXPECT_EQ(checked.stats[f].after.total, checked.stats[f].before.total);
    EXPECT_EQ(checked.stats[f].steps, 0);
    const FrameStatus expected = checked.stats[f].before.total == 0.0f ? FrameStatus::clean : FrameStatus::unchanged;
    EXPECT_EQ(checked.stats[f].status, expected);
  }
}

// check_xyzw on the frames stored (x, y, z, w) against check on the wxyz frames: every statistic, pair
// hit and broadphase count, with invalid and renormalised frames among them, on both ISAs, for batch
// sizes that leave frames outside the 4-frame transpose blocks; the corpus collides, so it is not vacuous
TEST(BatchEngine, CheckXyzwEqualsCheckOfTheWxyzCopy) {
  for (const Skeleton& skel : {fixtures::smpl24(), fixtures::robot()}) {
    Corpus c = make_corpus(skel, 607, 103);
    const std::size_t frame = static_cast<std::size_t>(skel.num_joints) * 4;
    c.rotations[3 * frame + 5] = std::numeric_limits<float>::quiet_NaN();
    for (int k = 0; k < 4; ++k) c.rotations[8 * frame + 4 * 2 + k] *= 1.0002f;  // within the tolerance
    for (int k = 0; k < 4; ++k) c.rotations[101 * frame + k] = 0.0f;
    std::vector<float> xyzw(c.rotations.size());
    for (std::size_t q = 0; q < c.rotations.size(); q += 4)
      for (std::size_t k = 0; k < 4; ++k) xyzw[q + k] = c.rotations[q + (k + 1) % 4];
    std::vector<Isa> isas = {Isa::baseline};
    if (cpu_has_avx2()) isas.push_back(Isa::avx2);
    for (const Isa isa : isas) {
      for (const int batch : {64, 13}) {
        SCOPED_TRACE("joints " + std::to_string(skel.num_joints) + " batch " + std::to_string(batch));
        const RunResult wxyz = run_check(c, quick_params(), batch, isa);
        BatchEngine engine(quick_params(), skel.num_joints, batch, isa);
        RunResult r{{}, std::vector<FrameStats>(static_cast<std::size_t>(c.frames)),
                    std::vector<std::int64_t>(static_cast<std::size_t>(skel.num_pairs()), 0), {}, {}};
        engine.check_xyzw(skel, xyzw, r.stats, r.hits_before);
        EXPECT_EQ(fixtures::stats_bytes(r.stats), fixtures::stats_bytes(wxyz.stats));
        EXPECT_EQ(r.hits_before, wxyz.hits_before);
        EXPECT_EQ(engine.broadphase_counters().tested, wxyz.counters.tested);
        EXPECT_EQ(engine.broadphase_counters().culled, wxyz.counters.culled);
        EXPECT_EQ(r.stats[3].status, FrameStatus::invalid);
        EXPECT_EQ(r.stats[101].status, FrameStatus::invalid);
        EXPECT_GT(std::count_if(r.stats.begin(), r.stats.end(), [](const FrameStats& s) { return s.before.total > 0.0f; }), 0);
      }
    }
  }
}

TEST(BatchEngine, CheckDoesNotAllocate) {
  const Corpus c = make_corpus(fixtures::smpl24(), 607, 100);
  BatchEngine engine(quick_params(), c.skel.num_joints, 32);
  std::vector<FrameStats> stats(static_cast<std::size_t>(c.frames));
  std::vector<std::int64_t> hits(static_cast<std::size_t>(c.skel.num_pairs()), 0);
  g_allocations = 0;
  g_count_allocations = true;
  engine.check(c.skel, c.rotations, stats, hits);
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // the counter does count: a vector allocation is seen
  g_count_allocations = true;
  std::vector<int> probe(3);
  g_count_allocations = false;
  EXPECT_GT(g_allocations.load(), 0);
}

TEST(BatchEngine, RepairStepDoesNotAllocate) {
  const Corpus c = make_corpus(fixtures::smpl24(), 608, 100);
  BatchEngine engine(quick_params(), c.skel.num_joints, 32);
  std::vector<float> rotations = c.rotations;
  std::vector<FrameStats> stats(static_cast<std::size_t>(c.frames));
  std::vector<std::int64_t> before(static_cast<std::size_t>(c.skel.num_pairs()), 0), after(before);
  g_allocations = 0;
  g_count_allocations = true;
  engine.repair(c.skel, rotations, stats, before, after);
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  int repaired = 0;
  for (const FrameStats& s : stats) repaired += s.steps > 0 ? 1 : 0;
  EXPECT_GT(repaired, 20);  // the call really ran repair steps
}

}  // namespace
}  // namespace declash::engine
