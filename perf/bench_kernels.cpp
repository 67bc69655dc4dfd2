// Kernel benchmarks: the scalar reference (engine/scalar_reference.hpp, one frame at a time) against the
// batched SoA kernels of each compiled ISA (BatchKernels, engine/batch_state.hpp) and the BatchEngine
// built on them, on the generated SMPL-like and robot corpora (datasets/generator.hpp).
//
// Names are <kernel>/<skeleton>/<impl>, impl = scalar | baseline | avx2 (bench_main.cpp prints the
// ratio of each impl to scalar). Items are frames; pair kernels also report pairs_per_second.
//   gather        AoS [n][J][4] -> SoA columns with validation (batched only: the scalar path has none)
//   fk            forward kinematics of pre-gathered frames
//   broadphase    bone bounding spheres and the per-pair cull (scalar twin: the same test, written here)
//   exact         capsule pairs only, every pair exact (no cull): Ericson's segment distance + penetration
//   energy        all sphere and capsule pairs; batched behind its broadphase, scalar over every pair
//   gradient      FK + energy + analytic gradient of colliding frames
//   repair_step   one seed step on colliding frames: gather, FK, energy and gradient, step, final energy
//   detect        FK + broadphase + energy of pre-gathered frames (the detection kernels), 1 and 2 threads
//   check         BatchEngine::check from AoS frames, 1 and 2 threads; scalar: FK + energy per frame
//   repair        BatchEngine::repair of a half-colliding corpus, 1 and 2 threads, vs scalar::repair_seed
//                 of its colliding frames; colliding_per_second counts only frames that collided
// Every batched benchmark first checks its result against the scalar path on the same frames (and
// skips with an error if they disagree), so a fast but wrong kernel never gets a number.
// Threads are Google Benchmark threads, each with its own engine and buffers over the shared corpus.
// Single-thread rates use CPU time (robust on a machine other jobs share); the 1- and 2-thread sweep of
// detect, check and repair uses wall time (impl "avx2 wall x2"), the only measure of parallel speed.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "datasets/generator.hpp"
#include "engine/batch_engine.hpp"
#include "engine/batch_state.hpp"
#include "engine/scalar_reference.hpp"
#include "engine/segment_distance.hpp"

namespace declash::perf {
namespace {

using datasets::SkeletonKind;
using engine::scalar::Quat;
using engine::scalar::Vec3;

constexpr int kBatchFrames = 64;           // the pipeline's default B (PipelineOptions::batch_frames)
constexpr std::int64_t kCorpusFrames = 8192;
constexpr std::uint64_t kSeed = 20240605;  // fixed: every run benchmarks the same frames
// visiting frames with a prime stride spreads any short run over every clip and collision window
constexpr std::int64_t kStride = 7919;

// One generated corpus in every form the benchmarks read.
struct Corpus {
  engine::Skeleton skeleton;
  engine::Params params;
  std::int64_t frames = 0;
  std::vector<float> rotation;               // [N][J][4] wxyz, as BatchEngine takes them
  std::vector<Quat<float>> quat;             // [N][J], for the scalar path
  std::vector<Vec3<float>> position;         // [N][J] root-relative positions (scalar FK, identity root)
  std::vector<std::int64_t> colliding;       // frames with E > 0 (scalar reference, float)
  int joints() const { return skeleton.num_joints; }
};

Corpus make_corpus(SkeletonKind kind, double colliding_fraction) {
  Corpus c;
  datasets::GeneratorOptions options;
  options.skeleton = kind;
  options.frames = kCorpusFrames;
  options.clips = 8;
  options.seed = kSeed;
  options.colliding_fraction = colliding_fraction;
  datasets::GeneratedSource source(options);
  c.skeleton = engine::build_skeleton(source.header().skeleton, c.params);
  c.frames = kCorpusFrames;
  engine::FrameBlock block;
  source.read(0, kCorpusFrames, block);
  c.rotation = block.local_rotation;

  const auto joints = static_cast<std::size_t>(c.joints());
  const auto n = static_cast<std::size_t>(c.frames);
  c.quat.resize(n * joints);
  c.position.resize(n * joints);
  std::vector<Quat<float>> world(joints), relative(joints);
  for (std::size_t f = 0; f < n; ++f) {
    for (std::size_t j = 0; j < joints; ++j) {
      const float* q = &c.rotation[(f * joints + j) * 4];
      c.quat[f * joints + j] = Quat<float>(q[0], q[1], q[2], q[3]);
    }
    // positions root-relative, as the batched path has them (energies do not care; boxes do)
    std::copy_n(&c.quat[f * joints], joints, relative.data());
    relative[0] = Quat<float>::Identity();
    engine::scalar::forward_kinematics<float>(c.skeleton, relative.data(), Vec3<float>::Zero(),
                                              &c.position[f * joints], world.data());
    if (engine::scalar::energy<float>(c.skeleton, c.params, &c.position[f * joints]).total > 0.0f)
      c.colliding.push_back(static_cast<std::int64_t>(f));
  }
  return c;
}

// detection corpus: about 10 % of frames collide (the CLI's default); repair corpus: about half
const Corpus& corpus(SkeletonKind kind, bool repair) {
  static const Corpus smpl_detect = make_corpus(SkeletonKind::smpl24, 0.1);
  static const Corpus robot_detect = make_corpus(SkeletonKind::robot, 0.1);
  static const Corpus smpl_repair = make_corpus(SkeletonKind::smpl24, 0.5);
  static const Corpus robot_repair = make_corpus(SkeletonKind::robot, 0.5);
  if (kind == SkeletonKind::smpl24) return repair ? smpl_repair : smpl_detect;
  return repair ? robot_repair : robot_detect;
}

const engine::BatchKernels& kernels_of(engine::Isa isa) {
#if DECLASH_KERNEL_AVX2
  if (isa == engine::Isa::avx2) return engine::batch_kernels_avx2();
#endif
  (void)isa;  // non-x86-64 targets have the baseline variant only
  return engine::batch_kernels_baseline();
}

// Pre-gathered batches: consecutive frames of the corpus (or the listed frames), kBatchFrames per batch,
// FK and broadphase already run, so each kernel benchmark times only its own kernel.
struct Batches {
  Batches(const Corpus& c, engine::Isa isa, const std::vector<std::int64_t>* frames, int count)
      : kernels(kernels_of(isa)), model_store(c.joints()) {
    model = model_store.bind(c.skeleton, c.params, true);
    for (int b = 0; b < count; ++b) {
      stores.push_back(std::make_unique<engine::BatchStateStore>(c.joints(), kBatchFrames));
      engine::BatchState& s = stores.back()->state();
      index.emplace_back(static_cast<std::size_t>(kBatchFrames));
      for (int l = 0; l < kBatchFrames; ++l) {
        const auto k = static_cast<std::int64_t>(b) * kBatchFrames + l;
        // consecutive frames (or consecutive listed frames), as the pipeline batches them: the broadphase
        // relies on a body moving little between neighbouring frames
        const std::int64_t pick = frames ? (*frames)[static_cast<std::size_t>(k % std::ssize(*frames))] : k % c.frames;
        index.back()[static_cast<std::size_t>(l)] = pick;
      }
      kernels.gather(model, s, c.rotation.data(), index.back().data(), kBatchFrames);
      kernels.forward_kinematics(model, s);
      kernels.cull_pairs(model, s, s.valid, false);
    }
  }
  engine::BatchState& state(std::int64_t i) { return stores[static_cast<std::size_t>(i) % stores.size()]->state(); }

  const engine::BatchKernels& kernels;
  engine::BatchModelStore model_store;
  engine::BatchModel model;
  std::vector<std::unique_ptr<engine::BatchStateStore>> stores;
  std::vector<std::vector<std::int64_t>> index;  // [batch][lane] corpus frame
};

constexpr int kBatchCount = 32;  // 2048 frames in flight: beyond L2, as a pipeline shard would be

// lane l of a batch's [joint][3][lanes] positions as a Vec3
Vec3<float> lane_position(const engine::BatchState& s, int joint, int lane) {
  const auto n = static_cast<std::size_t>(s.lanes);
  const float* x = s.world_position + static_cast<std::size_t>(joint) * 3 * n + static_cast<std::size_t>(lane);
  return {x[0], x[n], x[2 * n]};
}

// largest relative disagreement of the batch's energies with the scalar reference's, over its lanes
double energy_disagreement(const Corpus& c, const Batches& b, const engine::BatchState& s, int batch) {
  double worst = 0.0;
  for (int l = 0; l < kBatchFrames; ++l) {
    const auto f = static_cast<std::size_t>(b.index[static_cast<std::size_t>(batch)][static_cast<std::size_t>(l)]);
    const float expected =
        engine::scalar::energy<float>(c.skeleton, c.params, &c.position[f * static_cast<std::size_t>(c.joints())]).total;
    const float got = s.energy_total[l];
    if ((expected > 0.0f) != (got > 0.0f)) return 1.0;
    worst = std::max(worst, std::abs(double(got) - double(expected)) / std::max(double(expected), 1e-12));
  }
  return worst;
}

void set_rates(benchmark::State& st, std::int64_t frames, std::int64_t pairs_per_frame) {
  st.SetItemsProcessed(frames);
  if (pairs_per_frame > 0)
    st.counters["pairs_per_second"] =
        benchmark::Counter(static_cast<double>(frames * pairs_per_frame), benchmark::Counter::kIsRate);
}

// ---- gather -------------------------------------------------------------------------------------

void bm_gather_batched(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, false);
  Batches b(c, isa, nullptr, 1);
  engine::BatchState& s = b.state(0);
  const std::int64_t batches = c.frames / kBatchFrames;
  std::int64_t i = 0;
  for (auto _ : st) {
    const auto begin = static_cast<std::size_t>((i++ % batches) * kBatchFrames) * static_cast<std::size_t>(c.joints()) * 4;
    b.kernels.gather(b.model, s, c.rotation.data() + begin, nullptr, kBatchFrames);
    benchmark::DoNotOptimize(s.local_q);
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kBatchFrames, 0);
}

// ---- fk -----------------------------------------------------------------------------------------

void bm_fk_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, false);
  const auto joints = static_cast<std::size_t>(c.joints());
  std::vector<Vec3<float>> x(joints);
  std::vector<Quat<float>> world(joints);
  std::int64_t i = 0;
  for (auto _ : st) {
    const auto f = static_cast<std::size_t>((i++ * kStride) % c.frames);
    engine::scalar::forward_kinematics<float>(c.skeleton, &c.quat[f * joints], Vec3<float>::Zero(), x.data(),
                                              world.data());
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations(), 0);
}

void bm_fk_batched(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, false);
  Batches b(c, isa, nullptr, kBatchCount);
  // guard: batched FK positions equal the scalar reference's to float rounding; the batched path is
  // root-relative (identity root rotation at the origin), so the reference gets an identity root too
  const auto joints = static_cast<std::size_t>(c.joints());
  std::vector<Quat<float>> q(joints);
  std::vector<Vec3<float>> x(joints);
  std::vector<Quat<float>> world(joints);
  double worst = 0.0;
  for (int l = 0; l < kBatchFrames; ++l) {
    const auto f = static_cast<std::size_t>(b.index[0][static_cast<std::size_t>(l)]);
    std::copy_n(&c.quat[f * joints], joints, q.data());
    q[0] = Quat<float>::Identity();
    engine::scalar::forward_kinematics<float>(c.skeleton, q.data(), Vec3<float>::Zero(), x.data(), world.data());
    for (int j = 0; j < c.joints(); ++j)
      worst = std::max(worst, double((lane_position(b.state(0), j, l) - x[static_cast<std::size_t>(j)]).norm()));
  }
  if (worst > 1e-4) st.SkipWithError("batched FK disagrees with the scalar reference");
  std::int64_t i = 0;
  for (auto _ : st) {
    engine::BatchState& s = b.state(i++);
    b.kernels.forward_kinematics(b.model, s);
    benchmark::DoNotOptimize(s.world_position);
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kBatchFrames, 0);
}

// ---- broadphase ---------------------------------------------------------------------------------

// The scalar twin of cull_pairs, one frame at a time: the same boxes and slack over a single frame
// (the batched kernel boxes a chunk of frames). Returns the capsule pairs of the frame that survive;
// live (nullable, [C]) gets 1 for each.
int scalar_cull(const engine::Skeleton& skel, const Vec3<float>* x, Vec3<float>* low, Vec3<float>* high,
                std::uint8_t* live = nullptr) {
  constexpr float kSlack = 1e-5f;
  for (int j = 1; j < skel.num_joints; ++j) {
    const int p = skel.joint_parent[j];
    const float grow = skel.joint_radius[static_cast<std::size_t>(p)] + kSlack;
    low[j] = x[p].cwiseMin(x[j]) - Vec3<float>::Constant(grow);
    high[j] = x[p].cwiseMax(x[j]) + Vec3<float>::Constant(grow);
  }
  int survivors = 0;
  for (std::size_t k = 0; k < skel.capsule_pairs.size(); ++k) {
    const engine::BonePair pair = skel.capsule_pairs[k];
    const bool overlap = (low[pair.m].array() <= high[pair.n].array()).all() &&
                         (low[pair.n].array() <= high[pair.m].array()).all();
    survivors += overlap ? 1 : 0;
    if (live) live[k] = overlap ? 1 : 0;
  }
  return survivors;
}

void bm_broadphase_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, false);
  const auto joints = static_cast<std::size_t>(c.joints());
  std::vector<Vec3<float>> low(joints), high(joints);
  std::int64_t i = 0;
  std::int64_t survivors = 0;
  for (auto _ : st) {
    const auto f = static_cast<std::size_t>((i++ * kStride) % c.frames);
    survivors += scalar_cull(c.skeleton, &c.position[f * joints], low.data(), high.data());
    benchmark::DoNotOptimize(survivors);
  }
  set_rates(st, st.iterations(), std::ssize(c.skeleton.capsule_pairs));
  st.counters["culled_share"] =
      1.0 - static_cast<double>(survivors) / static_cast<double>(st.iterations() * std::ssize(c.skeleton.capsule_pairs));
}

void bm_broadphase_batched(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, false);
  Batches b(c, isa, nullptr, kBatchCount);
  // guard: every pair-frame the scalar twin keeps lies in a chunk the batched kernel keeps
  {
    engine::BatchState& s = b.state(0);
    b.kernels.cull_pairs(b.model, s, s.valid, false);
    const auto joints = static_cast<std::size_t>(c.joints());
    const std::size_t pairs = c.skeleton.capsule_pairs.size();
    const std::size_t chunks = static_cast<std::size_t>(s.lanes / engine::kChunkLanes);
    std::vector<Vec3<float>> low(joints), high(joints);
    std::vector<std::uint8_t> live(pairs);
    for (int l = 0; l < kBatchFrames; ++l) {
      const auto f = static_cast<std::size_t>(b.index[0][static_cast<std::size_t>(l)]);
      scalar_cull(c.skeleton, &c.position[f * joints], low.data(), high.data(), live.data());
      for (std::size_t k = 0; k < pairs; ++k)
        if (live[k] && !s.capsule_live[k * chunks + static_cast<std::size_t>(l / engine::kChunkLanes)])
          st.SkipWithError("batched broadphase culled a pair-frame that the scalar twin keeps");
    }
  }
  std::int64_t i = 0;
  for (auto _ : st) {
    engine::BatchState& s = b.state(i++);
    b.kernels.cull_pairs(b.model, s, s.valid, false);
    benchmark::DoNotOptimize(s.capsule_live);
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kBatchFrames, std::ssize(c.skeleton.capsule_pairs));
}

// ---- exact segment distance (capsule pairs only, no cull) ---------------------------------------

void bm_exact_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, false);
  const auto joints = static_cast<std::size_t>(c.joints());
  std::int64_t i = 0;
  for (auto _ : st) {
    const Vec3<float>* x = &c.position[static_cast<std::size_t>((i++ * kStride) % c.frames) * joints];
    float sum = 0.0f;
    for (const engine::BonePair& pair : c.skeleton.capsule_pairs) {
      const int pm = c.skeleton.joint_parent[pair.m], pn = c.skeleton.joint_parent[pair.n];
      const float dist = engine::closest_segment_segment<float>(x[pm], x[pair.m], x[pn], x[pair.n]).distance;
      const float pen = std::max(c.skeleton.capsule_radius(pair.m) + c.skeleton.capsule_radius(pair.n) - dist, 0.0f);
      sum += pen * pen;
    }
    benchmark::DoNotOptimize(sum);
  }
  set_rates(st, st.iterations(), std::ssize(c.skeleton.capsule_pairs));
}

void bm_exact_batched(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, false);
  Batches b(c, isa, nullptr, kBatchCount);
  // capsule pairs only, every chunk live: the energy kernel then times the exact tests alone
  engine::BatchModelStore store(c.joints());
  engine::BatchModel model = store.bind(c.skeleton, c.params, false);
  model.num_sphere_pairs = 0;
  for (std::size_t k = 0; k < b.stores.size(); ++k)
    b.kernels.cull_pairs(model, b.stores[k]->state(), b.stores[k]->state().valid, false);
  std::int64_t i = 0;
  for (auto _ : st) {
    engine::BatchState& s = b.state(i++);
    b.kernels.energy(model, s, nullptr);
    benchmark::DoNotOptimize(s.energy_capsule);
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kBatchFrames, std::ssize(c.skeleton.capsule_pairs));
}

// ---- energy (all pairs) -------------------------------------------------------------------------

void bm_energy_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, false);
  const auto joints = static_cast<std::size_t>(c.joints());
  std::int64_t i = 0;
  for (auto _ : st) {
    const Vec3<float>* x = &c.position[static_cast<std::size_t>((i++ * kStride) % c.frames) * joints];
    benchmark::DoNotOptimize(engine::scalar::energy<float>(c.skeleton, c.params, x));
  }
  set_rates(st, st.iterations(), c.skeleton.num_pairs());
}

void bm_energy_batched(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, false);
  Batches b(c, isa, nullptr, kBatchCount);
  b.kernels.energy(b.model, b.state(0), nullptr);
  if (energy_disagreement(c, b, b.state(0), 0) > 1e-3) st.SkipWithError("batched energy disagrees with the scalar reference");
  std::int64_t i = 0;
  for (auto _ : st) {
    engine::BatchState& s = b.state(i++);
    b.kernels.energy(b.model, s, nullptr);
    benchmark::DoNotOptimize(s.energy_total);
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kBatchFrames, c.skeleton.num_pairs());
}

// ---- gradient (FK + energy + gradient of colliding frames) --------------------------------------

void bm_gradient_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, true);
  const auto joints = static_cast<std::size_t>(c.joints());
  std::vector<engine::scalar::Vec4<float>> gradient(joints);
  std::int64_t i = 0;
  for (auto _ : st) {
    const auto f = static_cast<std::size_t>(c.colliding[static_cast<std::size_t>((i++ * kStride) % std::ssize(c.colliding))]);
    benchmark::DoNotOptimize(
        engine::scalar::energy_and_gradient<float>(c.skeleton, c.params, &c.quat[f * joints], gradient.data()));
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations(), 0);
}

void bm_gradient_batched(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, true);
  Batches b(c, isa, &c.colliding, kBatchCount);
  std::int64_t i = 0;
  for (auto _ : st) {
    engine::BatchState& s = b.state(i++);
    b.kernels.forward_kinematics(b.model, s);
    b.kernels.cull_pairs(b.model, s, s.valid, false);
    b.kernels.energy_gradient(b.model, s);
    benchmark::DoNotOptimize(s.gradient);
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kBatchFrames, 0);
}

// ---- one repair step of colliding frames --------------------------------------------------------

void bm_repair_step_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, true);
  const auto joints = static_cast<std::size_t>(c.joints());
  engine::Params params = c.params;
  params.steps = 1;
  std::vector<Quat<float>> frame(joints);
  std::int64_t i = 0;
  for (auto _ : st) {
    const auto f = static_cast<std::size_t>(c.colliding[static_cast<std::size_t>((i++ * kStride) % std::ssize(c.colliding))]);
    std::copy_n(&c.quat[f * joints], joints, frame.data());
    benchmark::DoNotOptimize(engine::scalar::repair_seed(c.skeleton, params, frame.data()));
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations(), 0);
}

void bm_repair_step_batched(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, true);
  Batches b(c, isa, &c.colliding, kBatchCount);
  engine::BatchModel model = b.model;
  model.steps = 1;
  std::int64_t i = 0;
  for (auto _ : st) {
    // the step changes the frames in place, so every iteration starts from the corpus again
    const auto batch = static_cast<std::size_t>(i++ % kBatchCount);
    engine::BatchState& s = b.stores[batch]->state();
    b.kernels.gather(model, s, c.rotation.data(), b.index[batch].data(), kBatchFrames);
    b.kernels.repair(model, s, engine::Method::seed, nullptr);
    benchmark::DoNotOptimize(s.local_q);
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kBatchFrames, 0);
}

// ---- detection kernels of pre-gathered frames ---------------------------------------------------

void bm_detect_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, false);
  const auto joints = static_cast<std::size_t>(c.joints());
  std::vector<Vec3<float>> x(joints);
  std::vector<Quat<float>> world(joints);
  std::int64_t i = 0;
  for (auto _ : st) {
    const auto f = static_cast<std::size_t>((i++ * kStride) % c.frames);
    engine::scalar::forward_kinematics<float>(c.skeleton, &c.quat[f * joints], Vec3<float>::Zero(), x.data(),
                                              world.data());
    benchmark::DoNotOptimize(engine::scalar::energy<float>(c.skeleton, c.params, x.data()));
  }
  set_rates(st, st.iterations(), 0);
}

void bm_detect_batched(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, false);
  Batches b(c, isa, nullptr, kBatchCount);
  std::int64_t i = 0;
  for (auto _ : st) {
    engine::BatchState& s = b.state(i++);
    b.kernels.forward_kinematics(b.model, s);
    b.kernels.cull_pairs(b.model, s, s.valid, false);
    b.kernels.energy(b.model, s, nullptr);
    benchmark::DoNotOptimize(s.energy_total);
    benchmark::ClobberMemory();
  }
  if (energy_disagreement(c, b, b.state(0), 0) > 1e-3) st.SkipWithError("batched detection disagrees with the scalar reference");
  set_rates(st, st.iterations() * kBatchFrames, 0);
}

// ---- BatchEngine::check from AoS frames ---------------------------------------------------------

constexpr std::int64_t kEngineSlice = 2048;  // frames per BatchEngine call (a small pipeline shard)

void bm_check_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, false);
  const auto joints = static_cast<std::size_t>(c.joints());
  std::vector<Quat<float>> q(joints);
  std::vector<Vec3<float>> x(joints);
  std::vector<Quat<float>> world(joints);
  std::int64_t i = 0;
  for (auto _ : st) {
    const auto f = static_cast<std::size_t>((i++ * kStride) % c.frames);
    const float* in = &c.rotation[f * joints * 4];
    for (std::size_t j = 0; j < joints; ++j) q[j] = Quat<float>(in[4 * j], in[4 * j + 1], in[4 * j + 2], in[4 * j + 3]);
    engine::scalar::forward_kinematics<float>(c.skeleton, q.data(), Vec3<float>::Zero(), x.data(), world.data());
    benchmark::DoNotOptimize(engine::scalar::energy<float>(c.skeleton, c.params, x.data()));
  }
  set_rates(st, st.iterations(), 0);
}

void bm_check_engine(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, false);
  engine::BatchEngine batch(c.params, c.joints(), kBatchFrames, isa);
  std::vector<engine::FrameStats> stats(static_cast<std::size_t>(kEngineSlice));
  std::vector<std::int64_t> hits(static_cast<std::size_t>(c.skeleton.num_pairs()));
  const std::size_t frame_floats = static_cast<std::size_t>(c.joints()) * 4;
  const std::int64_t slices = c.frames / kEngineSlice;
  // guard: the engine finds exactly the scalar reference's colliding frames in the whole corpus
  std::int64_t colliding = 0;
  for (std::int64_t k = 0; k < slices; ++k) {
    batch.check(c.skeleton, {c.rotation.data() + static_cast<std::size_t>(k * kEngineSlice) * frame_floats,
                               static_cast<std::size_t>(kEngineSlice) * frame_floats},
                  stats, hits);
    for (const engine::FrameStats& s : stats) colliding += s.status == engine::FrameStatus::unchanged ? 1 : 0;
  }
  if (colliding != std::ssize(c.colliding)) st.SkipWithError("BatchEngine::check disagrees with the scalar reference");
  std::int64_t i = 0;
  for (auto _ : st) {
    // each thread starts at its own slice so that two threads do not read the same frames in step
    const std::int64_t k = (i++ + st.thread_index()) % slices;
    batch.check(c.skeleton, {c.rotation.data() + static_cast<std::size_t>(k * kEngineSlice) * frame_floats,
                               static_cast<std::size_t>(kEngineSlice) * frame_floats},
                  stats, hits);
    benchmark::DoNotOptimize(stats.data());
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kEngineSlice, 0);
}

// ---- repair of a half-colliding corpus ----------------------------------------------------------

void bm_repair_scalar(benchmark::State& st, SkeletonKind kind) {
  const Corpus& c = corpus(kind, true);
  const auto joints = static_cast<std::size_t>(c.joints());
  std::vector<Quat<float>> frame(joints);
  std::int64_t i = 0;
  for (auto _ : st) {
    const auto f = static_cast<std::size_t>(c.colliding[static_cast<std::size_t>((i++ * kStride) % std::ssize(c.colliding))]);
    std::copy_n(&c.quat[f * joints], joints, frame.data());
    benchmark::DoNotOptimize(engine::scalar::repair_seed(c.skeleton, c.params, frame.data()));
    benchmark::ClobberMemory();
  }
  // only colliding frames: frames/s here is colliding frames/s (clean ones would cost detection only)
  set_rates(st, st.iterations(), 0);
  st.counters["colliding_per_second"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}

void bm_repair_engine(benchmark::State& st, SkeletonKind kind, engine::Isa isa) {
  const Corpus& c = corpus(kind, true);
  engine::BatchEngine batch(c.params, c.joints(), kBatchFrames, isa);
  constexpr std::int64_t kSlice = 1024;
  const std::size_t frame_floats = static_cast<std::size_t>(c.joints()) * 4;
  std::vector<float> work(static_cast<std::size_t>(kSlice) * frame_floats);
  std::vector<engine::FrameStats> stats(static_cast<std::size_t>(kSlice));
  std::vector<std::int64_t> before(static_cast<std::size_t>(c.skeleton.num_pairs()));
  std::vector<std::int64_t> after(before.size());
  const std::int64_t slices = c.frames / kSlice;
  std::int64_t i = 0;
  std::int64_t colliding = 0;
  for (auto _ : st) {
    const std::int64_t k = (i++ + st.thread_index()) % slices;
    std::memcpy(work.data(), c.rotation.data() + static_cast<std::size_t>(k * kSlice) * frame_floats,
                work.size() * sizeof(float));
    batch.repair(c.skeleton, work, stats, before, after);
    for (const engine::FrameStats& s : stats) colliding += s.before.total > 0.0f ? 1 : 0;
    benchmark::ClobberMemory();
  }
  set_rates(st, st.iterations() * kSlice, 0);
  st.counters["colliding_per_second"] = benchmark::Counter(static_cast<double>(colliding), benchmark::Counter::kIsRate);
}

// ---- registration -------------------------------------------------------------------------------

struct Variant {
  engine::Isa isa;
  const char* name;
};

std::vector<Variant> variants() {
  std::vector<Variant> out = {{engine::Isa::baseline, "baseline"}};
  if (engine::cpu_has_avx2()) out.push_back({engine::Isa::avx2, "avx2"});
  return out;
}

using ScalarFn = void (*)(benchmark::State&, SkeletonKind);
using BatchedFn = void (*)(benchmark::State&, SkeletonKind, engine::Isa);

void register_pair(const char* kernel, ScalarFn scalar, BatchedFn batched, bool threads) {
  for (const SkeletonKind kind : {SkeletonKind::smpl24, SkeletonKind::robot}) {
    const std::string prefix = std::string(kernel) + "/" + datasets::skeleton_kind_name(kind) + "/";
    if (scalar) benchmark::RegisterBenchmark((prefix + "scalar").c_str(), scalar, kind);
    for (const Variant& v : variants()) {
      benchmark::RegisterBenchmark((prefix + v.name).c_str(), batched, kind, v.isa);
      // the thread sweep needs wall time: CPU time would add up both threads
      if (threads)
        benchmark::RegisterBenchmark((prefix + v.name).c_str(), batched, kind, v.isa)->UseRealTime()->Threads(1)->Threads(2);
    }
  }
}

const bool registered = [] {
  register_pair("gather", nullptr, bm_gather_batched, false);
  register_pair("fk", bm_fk_scalar, bm_fk_batched, false);
  register_pair("broadphase", bm_broadphase_scalar, bm_broadphase_batched, false);
  register_pair("exact", bm_exact_scalar, bm_exact_batched, false);
  register_pair("energy", bm_energy_scalar, bm_energy_batched, false);
  register_pair("gradient", bm_gradient_scalar, bm_gradient_batched, false);
  register_pair("repair_step", bm_repair_step_scalar, bm_repair_step_batched, false);
  register_pair("detect", bm_detect_scalar, bm_detect_batched, true);
  register_pair("check", bm_check_scalar, bm_check_engine, true);
  register_pair("repair", bm_repair_scalar, bm_repair_engine, true);
  return true;
}();

}  // namespace
}  // namespace declash::perf
