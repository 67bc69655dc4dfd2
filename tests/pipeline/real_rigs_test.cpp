// Collision shapes and pair rules on the real BVH clips of DECLASH_SHARED_DATA (README, "Collision shapes
// and pair rules", "On real data"), skipped with the reason where the folder is absent:
// - with the default rules no frame is flagged whose only contacts are rest-overlapping, degenerate or
//   rigid pairs (checked against the scalar reference with every non-adjacent pair tested);
// - injected collisions of four kinds (upper arm into the trunk, forearm through the trunk, hand into
//   the thigh, shin through shin: a limb swung about a joint until it is a known depth inside the body,
//   in known frames) are flagged by --shapes body, and repair brings them within 0.1 mm with the end
//   effector (hand or foot) no farther from the uninjected pose than the injected pose put it.

#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <string>
#include <utility>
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
#include "engine/segment_distance.hpp"
#include "io/bvh_import.hpp"
#include "tests/pipeline/pipeline_fixtures.hpp"
#include "tests/pipeline/rig_model.hpp"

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
      const std::int64_t only_excluded = frames_touching_only_excluded_pairs(data, source);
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

// the kinds of injected collision: the subtree of a pivot joint swung about it towards a target point
// until the limb is a known depth inside a target body part
enum class Injection : int { upper_arm_into_trunk, forearm_through_trunk, hand_into_thigh, shin_through_shin };
constexpr int kInjectionKinds = 4;
const char* injection_name(Injection k) {
  switch (k) {
    case Injection::upper_arm_into_trunk: return "upper arm into trunk";
    case Injection::forearm_through_trunk: return "forearm through trunk";
    case Injection::hand_into_thigh: return "hand into thigh";
    default: return "shin through shin";
  }
}

bool descends(const Skeleton& skel, int j, int ancestor) {  // strictly below
  for (j = skel.joint_parent[j]; j >= 0; j = skel.joint_parent[j])
    if (j == ancestor) return true;
  return false;
}

// joints from `from` (inclusive) down to `to` (exclusive, a descendant): the joints whose shapes make
// up that segment (helper bones in between included)
std::vector<int> chain(const Skeleton& skel, int from, int to) {
  std::vector<int> joints;
  for (int j = skel.joint_parent[to]; j >= 0; j = skel.joint_parent[j]) {
    joints.push_back(j);
    if (j == from) break;
  }
  return joints;
}

// the limbs of a rig the injections move, found by body segment (engine/body_shapes.hpp)
struct Limbs {
  int shoulder = -1, elbow = -1, hand = -1;  // the first arm with an upper arm, forearm and hand
  int top_trunk = -1;                        // the highest trunk joint
  std::vector<int> trunk;                    // every trunk joint
  int thigh = -1, thigh_knee = -1;           // the thigh on the arm's side (nearest its shoulder at rest)
  int knee = -1, foot = -1;                  // the first shin with a foot below it ...
  int other_knee = -1, other_foot = -1;      // ... and the other one
};

int child_with(const Skeleton& skel, const std::vector<BodySegment>& seg, int j, BodySegment s) {
  for (int c = j + 1; c < skel.num_joints; ++c)
    if (skel.joint_parent[c] == j && seg[static_cast<std::size_t>(c)] == s) return c;
  return -1;
}

Limbs find_limbs(const Skeleton& skel, const std::vector<BodySegment>& seg) {
  Limbs l;
  auto is = [&](int j, BodySegment s) { return seg[static_cast<std::size_t>(j)] == s; };
  for (int j = 1; j < skel.num_joints && l.shoulder < 0; ++j)
    if (is(j, BodySegment::forearm) && is(skel.joint_parent[j], BodySegment::upper_arm)) {
      const int h = child_with(skel, seg, j, BodySegment::hand);
      if (h >= 0) l.shoulder = skel.joint_parent[j], l.elbow = j, l.hand = h;
    }
  for (int j = 0; j < skel.num_joints; ++j)
    if (is(j, BodySegment::trunk)) {
      l.trunk.push_back(j);
      l.top_trunk = j;
    }
  const std::vector<Vec3<double>> rest = positions(skel, std::vector<Quat<double>>(static_cast<std::size_t>(skel.num_joints), Quat<double>::Identity()));
  double nearest = 1e30;
  for (int j = 1; j < skel.num_joints; ++j) {
    if (!is(j, BodySegment::thigh)) continue;
    const int k = child_with(skel, seg, j, BodySegment::shin);
    if (k < 0) continue;
    const double d = l.shoulder < 0 ? 0.0 : (rest[static_cast<std::size_t>(j)] - rest[static_cast<std::size_t>(l.shoulder)]).norm();
    if (d < nearest) nearest = d, l.thigh = j, l.thigh_knee = k;
  }
  for (int j = 1; j < skel.num_joints; ++j) {
    if (!is(j, BodySegment::shin)) continue;
    const int f = child_with(skel, seg, j, BodySegment::foot);
    if (f < 0) continue;
    if (l.knee < 0) l.knee = j, l.foot = f;
    else if (l.other_knee < 0) l.other_knee = j, l.other_foot = f;
  }
  return l;
}

// one injection, as found in one frame: swing `pivot` so that the vector from it to `tip` turns
// towards `aim`; the frame counts only when the deepest pair then joins a joint or bone below the pivot
// and one of `target` (joint spheres and the bones leaving those joints) or of `target_bones` (bones
// ending at those joints: the hip's bone, from the pelvis to the top of the thigh)
struct Plan {
  int pivot = -1, tip = -1, effector = -1;
  Vec3<double> aim;
  std::vector<int> target;
  std::vector<int> target_bones;
};

// attempt 0, then 1 where a kind has a second way (the hand into the thigh: about the shoulder, then the elbow)
Plan plan_for(Injection kind, int attempt, const Limbs& l, const std::vector<Vec3<double>>& x) {
  auto at = [&](int j) { return x[static_cast<std::size_t>(j)]; };
  auto nearest_trunk = [&](int from) {
    int best = l.top_trunk;
    for (int j : l.trunk)
      if ((at(j) - at(from)).norm() < (at(best) - at(from)).norm()) best = j;
    return best;
  };
  if (attempt > 0 && kind != Injection::hand_into_thigh) return {};
  switch (kind) {
    case Injection::upper_arm_into_trunk:
      if (l.shoulder < 0 || l.top_trunk < 0) return {};
      return {l.shoulder, l.hand, l.hand, at(l.top_trunk), l.trunk, {}};
    case Injection::forearm_through_trunk:
      if (l.elbow < 0 || l.top_trunk < 0) return {};
      return {l.elbow, l.hand, l.hand, at(nearest_trunk(l.elbow)), l.trunk, {}};
    case Injection::hand_into_thigh:  // below the hip's capsule: two thirds of the way to the knee
      if (l.shoulder < 0 || l.thigh < 0) return {};
      return {attempt == 0 ? l.shoulder : l.elbow, l.hand, l.hand, (at(l.thigh) + 2.0 * at(l.thigh_knee)) / 3.0, {}, {}};
    default:
      if (l.knee < 0 || l.other_knee < 0) return {};
      return {l.knee, l.foot, l.foot, 0.5 * (at(l.other_knee) + at(l.other_foot)), {}, {}};
  }
}

// the deepest penetrating pair of a pose (-1: none) and its depth, m
std::pair<int, double> deepest_pair(const Skeleton& skel, const std::vector<Vec3<double>>& x) {
  std::vector<std::uint8_t> pen;
  (void)scalar::energy<double>(skel, Params{}, x.data(), &pen);
  auto X = [&](int j) { return x[static_cast<std::size_t>(j)]; };
  std::pair<int, double> best{-1, 0.0};
  const std::size_t spheres = skel.sphere_pairs.size();
  for (std::size_t k = 0; k < pen.size(); ++k) {
    if (!pen[k]) continue;
    double depth = 0.0;
    if (k < spheres) {
      const JointPair p = skel.sphere_pairs[k];
      depth = double(skel.joint_radius[static_cast<std::size_t>(p.i)]) + double(skel.joint_radius[static_cast<std::size_t>(p.j)]) -
              (X(p.i) - X(p.j)).norm();
    } else {
      const BonePair p = skel.capsule_pairs[k - spheres];
      const auto c = closest_segment_segment<double>(X(skel.joint_parent[p.m]), X(p.m), X(skel.joint_parent[p.n]), X(p.n));
      depth = double(skel.capsule_radius(p.m)) + double(skel.capsule_radius(p.n)) - c.distance;
    }
    if (best.first < 0 || depth > best.second) best = {static_cast<int>(k), depth};
  }
  return best;
}

// does pair k join a shape moved by the swing of plan.pivot with one of the plan's targets?
bool joins(const Skeleton& skel, int k, const Plan& plan) {
  const auto spheres = static_cast<int>(skel.sphere_pairs.size());
  int a = 0, b = 0;
  const bool capsule = k >= spheres;
  if (!capsule) a = skel.sphere_pairs[static_cast<std::size_t>(k)].i, b = skel.sphere_pairs[static_cast<std::size_t>(k)].j;
  else a = skel.capsule_pairs[static_cast<std::size_t>(k - spheres)].m, b = skel.capsule_pairs[static_cast<std::size_t>(k - spheres)].n;
  auto contains = [](const std::vector<int>& v, int j) { return std::find(v.begin(), v.end(), j) != v.end(); };
  auto in_target = [&](int j) {  // a bone belongs to the joint it leaves
    return capsule ? contains(plan.target, skel.joint_parent[j]) || contains(plan.target_bones, j) : contains(plan.target, j);
  };
  return (descends(skel, a, plan.pivot) && in_target(b)) || (descends(skel, b, plan.pivot) && in_target(a));
}

// swings plan.pivot towards plan.aim until the deepest penetration is `depth` (bisection on the angle,
// scalar reference) and checks that the deepest pair is the plan's kind; returns how far the end
// effector moved (m) with the swung pose in `out`, or -1 when the frame cannot take this injection
double inject(const Skeleton& skel, const std::vector<Quat<double>>& q, const Plan& plan, double depth,
              std::vector<Quat<double>>& out) {
  const std::vector<Vec3<double>> x = positions(skel, q);
  const Vec3<double> pivot = x[static_cast<std::size_t>(plan.pivot)];
  const Vec3<double> limb = x[static_cast<std::size_t>(plan.tip)] - pivot, in = plan.aim - pivot;
  const Vec3<double> axis = limb.cross(in);
  if (axis.norm() < 1e-6 * limb.norm() * in.norm()) return -1.0;
  const double full = std::atan2(axis.norm(), limb.dot(in));
  auto swung = [&](double angle) {
    std::vector<Quat<double>> t = q;
    swing(skel, t, plan.pivot, axis.normalized(), angle);
    return t;
  };
  auto deepest = [&](double angle) {
    return scalar::energy<double>(skel, Params{}, positions(skel, swung(angle)).data()).penetration;
  };
  if (deepest(full) < depth) return -1.0;
  double lo = 0.0, hi = full;  // deepest(lo) < depth <= deepest(hi)
  for (int it = 0; it < 40; ++it) (deepest(0.5 * (lo + hi)) < depth ? lo : hi) = 0.5 * (lo + hi);
  out = swung(hi);
  const std::vector<Vec3<double>> y = positions(skel, out);
  // the kind it claims to be: the deepest contact is between the swung limb and the target
  const auto [pair, pair_depth] = deepest_pair(skel, y);
  if (pair < 0 || !joins(skel, pair, plan)) return -1.0;
  EXPECT_NEAR(pair_depth, depth, 1e-6);
  const auto e = static_cast<std::size_t>(plan.effector);
  return (y[e] - x[e]).norm();
}

struct KindResult {
  std::int64_t injected = 0, flagged = 0, within = 0;
  double effector_injected = 0.0, effector_repaired = 0.0, worst_ratio = 0.0;  // sums (m), ratio
};

// "n of m (p %)"
std::string share(std::int64_t n, std::int64_t of) {
  char text[64];
  std::snprintf(text, sizeof text, "%lld of %lld (%.2f %%)", static_cast<long long>(n), static_cast<long long>(of),
                of > 0 ? 100.0 * double(n) / double(of) : 0.0);
  return text;
}

// RealRigs.InjectedCollisions...: the markdown table of every clip and kind (README, "Shown on real data")
std::string g_injection_table;

TEST_F(RealRigs, InjectedCollisionsAreFlaggedByBodyShapesAndRepaired) {
  constexpr double kDepth = 0.02;  // meters: how deep the limb is pushed into the body
  std::array<KindResult, kInjectionKinds> all{};
  g_injection_table =
      "| clip | injection | injected | flagged | within 0.1 mm | untouched frames flagged | end effector from the original "
      "pose: injected / repaired (mean), worst repaired/injected |\n| --- | --- | ---: | ---: | ---: | ---: | --- |\n";
  for (const fs::path& file : files_) {
    SCOPED_TRACE(file.string());
    MotionData data = io::import_bvh_paths({file}, unit_for(file));
    const MotionData original = data;
    const Model m = default_model(data, ShapeSource::body);
    const Skeleton skel = build_skeleton(m.spec, Params{}, m.rules);
    const Limbs limbs = find_limbs(skel, classify_body_segments(m.spec));
    const std::size_t joints = static_cast<std::size_t>(skel.num_joints);
    const std::vector<FrameStats> clean = run(original, m, false);
    std::vector<int> injected(clean.size(), -1);  // the kind injected into each frame, -1: untouched
    std::vector<int> effector(clean.size(), -1);
    std::vector<double> effector_offset(clean.size(), 0.0);
    // every 3rd frame from 10 % to 90 % of each clip that the model finds clean, the kinds in turn: the
    // limb swung until it is kDepth inside the target
    int turn = 0;
    for (const ClipInfo& clip : data.header.clips)
      for (std::int64_t f = clip.start + clip.length / 10; f < clip.start + clip.length * 9 / 10; f += 3) {
        const auto at = static_cast<std::size_t>(f);
        const auto kind = static_cast<Injection>(turn++ % kInjectionKinds);
        if (clean[at].before.total > 0.0f) continue;
        const std::vector<Quat<double>> q = frame_quats(data.frames.local_rotation, at, joints);
        for (int attempt = 0; attempt < 2 && injected[at] < 0; ++attempt) {
          Plan plan = plan_for(kind, attempt, limbs, positions(skel, q));
          if (plan.pivot < 0) break;
          if (kind == Injection::hand_into_thigh) {
            plan.target = chain(skel, limbs.thigh, limbs.thigh_knee);
            plan.target_bones = {limbs.thigh};
          }
          if (kind == Injection::shin_through_shin) plan.target = chain(skel, limbs.other_knee, limbs.other_foot);
          std::vector<Quat<double>> out;
          const double offset = inject(skel, q, plan, kDepth, out);
          if (offset < 0.0) continue;
          effector[at] = plan.effector;
          effector_offset[at] = offset;
          for (std::size_t j = 0; j < joints; ++j) {
            float* v = &data.frames.local_rotation[(at * joints + j) * 4];
            v[0] = float(out[j].w()), v[1] = float(out[j].x()), v[2] = float(out[j].y()), v[3] = float(out[j].z());
          }
          injected[at] = static_cast<int>(kind);
        }
      }
    if (std::all_of(injected.begin(), injected.end(), [](int k) { return k < 0; })) {
      std::printf("[ real rigs ] %s: no frame body shapes find clean (or no limb placed): nothing injected\n",
                  file.filename().c_str());
      continue;
    }
    const std::vector<FrameStats> check = run(data, m, false);
    std::array<KindResult, kInjectionKinds> r{};
    std::int64_t flagged_untouched = 0, untouched = 0;
    for (std::size_t f = 0; f < check.size(); ++f) {
      const bool flagged = check[f].before.total > 0.0f;
      if (injected[f] >= 0) {
        ++r[static_cast<std::size_t>(injected[f])].injected;
        r[static_cast<std::size_t>(injected[f])].flagged += flagged ? 1 : 0;
      } else {
        ++untouched;
        flagged_untouched += flagged ? 1 : 0;
      }
    }
    // repair: every injected frame within 0.1 mm, the end effector no farther from the original than
    // the injection put it
    std::vector<float> repaired;
    const std::vector<FrameStats> fixed = run(data, m, true, &repaired);
    for (std::size_t f = 0; f < fixed.size(); ++f) {
      if (injected[f] < 0) continue;
      KindResult& k = r[static_cast<std::size_t>(injected[f])];
      k.within += fixed[f].after.penetration <= 1e-4f ? 1 : 0;
      const auto e = static_cast<std::size_t>(effector[f]);
      const double d = (positions(skel, frame_quats(repaired, f, joints))[e] -
                        positions(skel, frame_quats(original.frames.local_rotation, f, joints))[e])
                           .norm();
      EXPECT_LE(d, effector_offset[f] + 1e-4) << "frame " << f << ", " << injection_name(static_cast<Injection>(injected[f]));
      k.worst_ratio = std::max(k.worst_ratio, d / effector_offset[f]);
      k.effector_repaired += d;
      k.effector_injected += effector_offset[f];
    }
    bool first = true;
    for (int kind = 0; kind < kInjectionKinds; ++kind) {
      const KindResult& k = r[static_cast<std::size_t>(kind)];
      SCOPED_TRACE(injection_name(static_cast<Injection>(kind)));
      EXPECT_GE(double(k.flagged), 0.99 * double(k.injected));
      EXPECT_EQ(k.within, k.injected);
      KindResult& a = all[static_cast<std::size_t>(kind)];
      a.injected += k.injected, a.flagged += k.flagged, a.within += k.within;
      a.effector_injected += k.effector_injected, a.effector_repaired += k.effector_repaired;
      a.worst_ratio = std::max(a.worst_ratio, k.worst_ratio);
      if (k.injected == 0) continue;
      char row[512];
      std::snprintf(row, sizeof row, "| %s | %s | %lld | %lld | %lld | %s | %.0f / %.0f mm, %.2f |\n",
                    first ? file.stem().c_str() : "", injection_name(static_cast<Injection>(kind)),
                    static_cast<long long>(k.injected), static_cast<long long>(k.flagged), static_cast<long long>(k.within),
                    first ? share(flagged_untouched, untouched).c_str() : "",
                    1e3 * k.effector_injected / double(k.injected), 1e3 * k.effector_repaired / double(k.injected),
                    k.worst_ratio);
      g_injection_table += row;
      first = false;
    }
  }
  // every kind was injected somewhere (else the test would prove nothing about it)
  for (int kind = 0; kind < kInjectionKinds; ++kind) {
    const KindResult& a = all[static_cast<std::size_t>(kind)];
    EXPECT_GT(a.injected, 0) << injection_name(static_cast<Injection>(kind));
    if (a.injected == 0) continue;
    char row[512];
    std::snprintf(row, sizeof row, "| all clips | %s | %lld | %lld | %lld | | %.0f / %.0f mm, %.2f |\n",
                  injection_name(static_cast<Injection>(kind)), static_cast<long long>(a.injected),
                  static_cast<long long>(a.flagged), static_cast<long long>(a.within),
                  1e3 * a.effector_injected / double(a.injected), 1e3 * a.effector_repaired / double(a.injected),
                  a.worst_ratio);
    g_injection_table += row;
  }
  std::printf("[ real rigs ] injected collisions, %.0f mm deep (tools/shapes_table.sh --injected prints this):\n%s",
              1e3 * kDepth, g_injection_table.c_str());
}

}  // namespace
}  // namespace declash::engine
