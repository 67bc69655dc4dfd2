#pragma once
// The collision model check and repair use by default (cli/model_options.cpp: rest-overlap, degenerate
// and rigid rules) for motion held in memory, a pipeline run with it, and scalar FK of one frame: shared
// by the tests of real rigs and of built rigs with helper and facial bones.

#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <cstdint>
#include <new>
#include <set>
#include <string>
#include <vector>

#include "engine/collision_shapes.hpp"
#include "engine/pipeline/memory_frames.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/rigid_pairs.hpp"
#include "engine/scalar_reference.hpp"
#include "tests/pipeline/pipeline_fixtures.hpp"

namespace declash::engine {

struct Model {
  SkeletonSpec spec;
  PairRules rules;
};

// the defaults of check and repair (cli/model_options.cpp) for the data, with the given shapes
inline Model default_model(const MotionData& data, ShapeSource source) {
  Model m;
  m.spec = data.header.skeleton;
  CollisionShapes shapes;
  shapes.source = source;
  if (!shapes.is_seed()) apply_shapes(m.spec, resolve_shapes(m.spec, shapes, Params{}.rho));
  m.rules.degenerate = true;
  m.rules.rest_overlap = true;
  const Skeleton all = build_skeleton(m.spec, Params{}, PairRules{});
  PairDistanceRange range(all);
  const std::int64_t frames = data.header.num_frames, samples = std::min<std::int64_t>(frames, 256);
  const std::size_t per_frame = static_cast<std::size_t>(data.header.num_joints()) * 4;
  for (std::int64_t i = 0; i < samples; ++i)
    range.add_frame(data.frames.local_rotation.data() + static_cast<std::size_t>(i * frames / samples) * per_frame);
  if (range.moving_pairs(1e-3) * 2 >= all.num_pairs()) m.rules.rigid = range.rigid_pairs(1e-3);
  return m;
}

inline std::vector<FrameStats> run(const MotionData& data, const Model& m, bool repair, std::vector<float>* rotations = nullptr) {
  MemorySource source(data, 256);
  PipelineOptions options;
  options.repair = repair;
  options.threads = 2;
  options.shapes = &m.spec;
  options.pair_rules = m.rules;
  Params params;
  params.method = Method::separate;
  params.exclude_rest_overlaps = true;
  fixtures::MemorySink sink;
  {
    tbb::task_scheduler_handle workers{tbb::attach{}};
    (void)run_pipeline(source, sink, params, options);
    (void)tbb::finalize(workers, std::nothrow);
  }
  if (rotations) *rotations = sink.rotations;
  return sink.frame_stats;
}

inline std::vector<scalar::Quat<double>> frame_quats(const std::vector<float>& rot, std::size_t f, std::size_t joints) {
  std::vector<scalar::Quat<double>> q(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    const float* v = &rot[(f * joints + j) * 4];
    q[j] = scalar::Quat<double>(v[0], v[1], v[2], v[3]).normalized();
  }
  return q;
}

inline std::vector<scalar::Vec3<double>> positions(const Skeleton& skel, const std::vector<scalar::Quat<double>>& q) {
  std::vector<scalar::Vec3<double>> x(q.size());
  std::vector<scalar::Quat<double>> world(q.size());
  scalar::forward_kinematics<double>(skel, q.data(), scalar::Vec3<double>::Zero(), x.data(), world.data());
  return x;
}

// Runs check with the defaults and returns the frames (every third) whose only contacts, with every
// non-adjacent pair tested by the scalar reference, are pairs the rules excluded; a test failure for each
// such frame that the run flags.
inline std::int64_t frames_touching_only_excluded_pairs(const MotionData& data, ShapeSource source) {
  const Model m = default_model(data, source);
  const Skeleton rules = build_skeleton(m.spec, Params{}, m.rules);
  const Skeleton all = build_skeleton(m.spec, Params{}, PairRules{});
  // names of the pairs a rule took out (the pairs "all" tests that "rules" does not)
  std::set<std::string> tested;
  for (int k = 0; k < rules.num_pairs(); ++k) tested.insert(pair_name(rules, k));
  const std::vector<FrameStats> stats = run(data, m, false);
  const std::size_t joints = static_cast<std::size_t>(data.header.num_joints());
  std::int64_t only_excluded = 0;
  for (std::size_t f = 0; f < stats.size(); f += 3) {
    std::vector<std::uint8_t> pen;
    (void)scalar::energy<double>(all, Params{}, positions(all, frame_quats(data.frames.local_rotation, f, joints)).data(), &pen);
    bool any = false, any_tested = false;
    for (std::size_t k = 0; k < pen.size(); ++k) {
      if (!pen[k]) continue;
      any = true;
      any_tested = any_tested || tested.count(pair_name(all, static_cast<int>(k))) > 0;
    }
    if (any && !any_tested) {
      ++only_excluded;
      EXPECT_EQ(stats[f].before.total, 0.0f) << "frame " << f << ": only excluded pairs touch, yet it is flagged";
    }
  }
  return only_excluded;
}

}  // namespace declash::engine
