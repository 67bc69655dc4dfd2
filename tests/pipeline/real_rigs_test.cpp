// Collision shapes and pair rules on the real BVH clips of DECLASH_SHARED_DATA (README, "Collision shapes
// and pair rules", "On real data"), skipped with the reason where the folder is absent:
// - with the default rules no frame is flagged whose only contacts are rest-overlapping, degenerate or
//   rigid pairs (checked against the scalar reference with every non-adjacent pair tested);
// - injected collisions (the upper arm swung about the shoulder until the arm is a known depth inside
//   the body, in known frames) are flagged by --shapes body, and repair brings them within 0.1 mm with
//   the hand no farther from the uninjected pose than the injected pose put it.

#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <new>
#include <set>

#include "engine/body_shapes.hpp"
#include "engine/collision_shapes.hpp"
#include "engine/pipeline/memory_frames.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/rigid_pairs.hpp"
#include "engine/scalar_reference.hpp"
#include "io/bvh_import.hpp"
#include "tests/pipeline/pipeline_fixtures.hpp"

namespace declash::engine {
namespace {

namespace fs = std::filesystem;
using scalar::Quat;
using scalar::Vec3;

std::vector<fs::path> real_bvh_files() {
  std::vector<fs::path> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(DECLASH_SHARED_DATA, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->path().extension() == ".bvh") files.push_back(it->path());
  std::sort(files.begin(), files.end());
  return files;
}

// as tests/io/bvh_real_data_test.cpp: CMU-derived files are in 0.056 m units, PyMO's in inches
io::LengthUnit unit_for(const fs::path& file) {
  const std::string folder = file.parent_path().filename().string();
  if (folder == "cmu" || folder == "xia") return *io::parse_length_unit("0.056");
  if (folder == "pymo") return *io::parse_length_unit("in");
  return io::centimeters();
}

struct Model {
  SkeletonSpec spec;
  PairRules rules;
};

// the defaults of check and repair (cli/model_options.cpp) for the data, with the given shapes
Model default_model(const MotionData& data, ShapeSource source) {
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

std::vector<FrameStats> run(const MotionData& data, const Model& m, bool repair, std::vector<float>* rotations = nullptr) {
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

std::vector<Quat<double>> frame_quats(const std::vector<float>& rot, std::size_t f, std::size_t joints) {
  std::vector<Quat<double>> q(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    const float* v = &rot[(f * joints + j) * 4];
    q[j] = Quat<double>(v[0], v[1], v[2], v[3]).normalized();
  }
  return q;
}

std::vector<Vec3<double>> positions(const Skeleton& skel, const std::vector<Quat<double>>& q) {
  std::vector<Vec3<double>> x(q.size());
  std::vector<Quat<double>> world(q.size());
  scalar::forward_kinematics<double>(skel, q.data(), Vec3<double>::Zero(), x.data(), world.data());
  return x;
}

class RealRigs : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(DECLASH_SHARED_DATA)) GTEST_SKIP() << "no real data folder at " << DECLASH_SHARED_DATA;
    files_ = real_bvh_files();
    if (files_.empty()) GTEST_SKIP() << "no .bvh files under " << DECLASH_SHARED_DATA;
  }
  std::vector<fs::path> files_;
};

TEST_F(RealRigs, DefaultsFlagNoFrameWhoseOnlyContactsAreExcludedPairs) {
  for (const fs::path& file : files_) {
    SCOPED_TRACE(file.string());
    const MotionData data = io::import_bvh_paths({file}, unit_for(file));
    for (ShapeSource source : {ShapeSource::seed, ShapeSource::body}) {
      SCOPED_TRACE(shape_source_name(source));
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
      std::printf("[ real rigs ] %s %s: %lld sampled frames touch only excluded pairs\n", file.filename().c_str(),
                  shape_source_name(source), static_cast<long long>(only_excluded));
    }
  }
}

// rotates the subtree of joint u about the world axis `axis` through x_u by angle: the new local
// rotation of u is parent_world^-1 * R * parent_world * local_u
void swing(const Skeleton& skel, std::vector<Quat<double>>& q, int u, const Vec3<double>& axis, double angle) {
  Quat<double> parent_world = Quat<double>::Identity();
  for (int j = skel.joint_parent[u]; j >= 0; j = skel.joint_parent[j]) parent_world = q[j] * parent_world;
  const Quat<double> r(Eigen::AngleAxisd(angle, axis));
  q[u] = (parent_world.conjugate() * r * parent_world * q[u]).normalized();
}

TEST_F(RealRigs, InjectedCollisionsAreFlaggedByBodyShapesAndRepaired) {
  constexpr double kDepth = 0.02;  // meters: how deep the arm is pushed into the body
  for (const fs::path& file : files_) {
    SCOPED_TRACE(file.string());
    MotionData data = io::import_bvh_paths({file}, unit_for(file));
    const MotionData original = data;
    const Model m = default_model(data, ShapeSource::body);
    const Skeleton skel = build_skeleton(m.spec, Params{}, m.rules);
    const std::vector<BodySegment> seg = classify_body_segments(m.spec);
    // the first upper arm with a forearm and hand below it, and the trunk joint nearest its shoulder
    int upper = -1, hand = -1, trunk = -1;
    for (int j = 1; j < skel.num_joints && upper < 0; ++j)
      if (seg[static_cast<std::size_t>(j)] == BodySegment::forearm && seg[static_cast<std::size_t>(skel.joint_parent[j])] == BodySegment::upper_arm)
        for (int h = j + 1; h < skel.num_joints; ++h)
          if (skel.joint_parent[h] == j && seg[static_cast<std::size_t>(h)] == BodySegment::hand) {
            upper = skel.joint_parent[j];
            hand = h;
            break;
          }
    for (int j = 0; j < skel.num_joints; ++j)
      if (seg[static_cast<std::size_t>(j)] == BodySegment::trunk) trunk = j;  // the highest trunk joint
    if (upper < 0 || trunk < 0) {
      std::printf("[ real rigs ] %s: no arm or trunk placed, skipped\n", file.filename().c_str());
      continue;
    }
    const std::size_t joints = static_cast<std::size_t>(skel.num_joints);
    const std::vector<FrameStats> clean = run(original, m, false);
    std::vector<std::uint8_t> injected(clean.size(), 0);
    std::vector<double> hand_offset(clean.size(), 0.0);
    // frames every 6th from 10 % to 90 % of each clip that the model finds clean, swung until kDepth deep
    for (const ClipInfo& clip : data.header.clips)
      for (std::int64_t f = clip.start + clip.length / 10; f < clip.start + clip.length * 9 / 10; f += 6) {
        const auto at = static_cast<std::size_t>(f);
        if (clean[at].before.total > 0.0f) continue;
        std::vector<Quat<double>> q = frame_quats(data.frames.local_rotation, at, joints);
        const std::vector<Vec3<double>> x = positions(skel, q);
        const Vec3<double> arm = x[static_cast<std::size_t>(hand)] - x[static_cast<std::size_t>(upper)];
        const Vec3<double> in = x[static_cast<std::size_t>(trunk)] - x[static_cast<std::size_t>(upper)];
        const Vec3<double> axis = arm.cross(in);
        if (axis.norm() < 1e-6 * arm.norm() * in.norm()) continue;
        const double full = std::atan2(axis.norm(), arm.dot(in));
        auto depth = [&](double angle) {
          std::vector<Quat<double>> t = q;
          swing(skel, t, upper, axis.normalized(), angle);
          return scalar::energy<double>(skel, Params{}, positions(skel, t).data()).penetration;
        };
        if (depth(full) < kDepth) continue;
        double lo = 0.0, hi = full;  // depth(lo) < kDepth <= depth(hi)
        for (int it = 0; it < 40; ++it) (depth(0.5 * (lo + hi)) < kDepth ? lo : hi) = 0.5 * (lo + hi);
        swing(skel, q, upper, axis.normalized(), hi);
        hand_offset[at] = (positions(skel, q)[static_cast<std::size_t>(hand)] - x[static_cast<std::size_t>(hand)]).norm();
        for (std::size_t j = 0; j < joints; ++j) {
          float* v = &data.frames.local_rotation[(at * joints + j) * 4];
          v[0] = float(q[j].w()), v[1] = float(q[j].x()), v[2] = float(q[j].y()), v[3] = float(q[j].z());
        }
        injected[at] = 1;
      }
    const std::int64_t n_injected = std::count(injected.begin(), injected.end(), 1);
    if (n_injected == 0) continue;
    const std::vector<FrameStats> check = run(data, m, false);
    std::int64_t flagged_injected = 0, flagged_untouched = 0, untouched = 0;
    for (std::size_t f = 0; f < check.size(); ++f) {
      if (injected[f]) flagged_injected += check[f].before.total > 0.0f ? 1 : 0;
      else {
        ++untouched;
        flagged_untouched += check[f].before.total > 0.0f ? 1 : 0;
      }
    }
    EXPECT_GE(double(flagged_injected), 0.99 * double(n_injected));
    // repair: every injected frame within 0.1 mm, the hand no farther from the original than the injection put it
    std::vector<float> repaired;
    const std::vector<FrameStats> fixed = run(data, m, true, &repaired);
    std::int64_t within = 0;
    double worst_ratio = 0.0, mean_hand = 0.0, mean_injected = 0.0;
    for (std::size_t f = 0; f < fixed.size(); ++f) {
      if (!injected[f]) continue;
      within += fixed[f].after.penetration <= 1e-4f ? 1 : 0;
      const double d = (positions(skel, frame_quats(repaired, f, joints))[static_cast<std::size_t>(hand)] -
                        positions(skel, frame_quats(original.frames.local_rotation, f, joints))[static_cast<std::size_t>(hand)])
                           .norm();
      EXPECT_LE(d, hand_offset[f] + 1e-4) << "frame " << f;
      worst_ratio = std::max(worst_ratio, d / hand_offset[f]);
      mean_hand += d;
      mean_injected += hand_offset[f];
    }
    EXPECT_EQ(within, n_injected);
    std::printf("[ real rigs ] %s: %lld injected (%.0f mm deep), %lld flagged; untouched flagged %lld of %lld (%.2f %%); "
                "repaired within 0.1 mm %lld; hand from original: injected %.1f mm, repaired %.1f mm (mean), worst ratio %.2f\n",
                file.filename().c_str(), static_cast<long long>(n_injected), 1e3 * kDepth,
                static_cast<long long>(flagged_injected), static_cast<long long>(flagged_untouched),
                static_cast<long long>(untouched), untouched ? 100.0 * double(flagged_untouched) / double(untouched) : 0.0,
                static_cast<long long>(within), 1e3 * mean_injected / double(n_injected),
                1e3 * mean_hand / double(n_injected), worst_ratio);
  }
}

}  // namespace
}  // namespace declash::engine
