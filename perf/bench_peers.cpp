// Peers in the same run: MuJoCo (mj_kinematics + mj_collision) and FCL (capsule and sphere distance)
// on exactly declash's collision model of the SMPL-like skeleton, against the batched engine and the
// scalar reference, plus how often they agree on which frames collide.
//
// The MJCF is built in code from the skeleton: body j sits at its rest offset t_j in its parent with a
// ball joint, so MuJoCo's FK is declash's (x_j = x_p + R_p t_j, R_j = R_p R(q_j)) and qpos is the
// frame's wxyz quaternions, joint after joint. Every joint carries a sphere of radius r_j, and every
// non-root joint j a capsule in its parent's body from the origin to t_j, radius r_p (bone j). All geoms
// have contype = conaffinity = 0, and one <contact><pair> per declash sphere and capsule pair, so MuJoCo
// tests exactly declash's pairs; a frame collides when some contact has dist < 0 (margin 0).
// FCL gets the same spheres and capsules (fcl::Capsule along z, centred) placed from the scalar FK, and
// a frame collides when some pair's fcl::distance is <= 0 (FCL reports -1 for intersecting shapes).
// Names are peers/smpl24/<impl>; bench_main.cpp prints the ratio to `scalar` (scalar FK + energy).

#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fcl/narrowphase/distance.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "datasets/generator.hpp"
#include "engine/batch_engine.hpp"
#include "engine/scalar_reference.hpp"

namespace declash::perf {
namespace {

using engine::scalar::Quat;
using engine::scalar::Vec3;

constexpr std::int64_t kFrames = 4096;
constexpr std::int64_t kFclFrames = 1024;  // FCL is the slowest peer: its agreement uses fewer frames
constexpr std::uint64_t kSeed = 20240605;

struct PeerCorpus {
  engine::Skeleton skeleton;
  engine::Params params;
  std::vector<float> rotation;         // [N][J][4] wxyz
  std::vector<Quat<float>> quat;       // [N][J]
  std::vector<std::uint8_t> collides;  // [N] declash's verdict (BatchEngine::check)
  int joints() const { return skeleton.num_joints; }
};

const PeerCorpus& corpus() {
  static const PeerCorpus c = [] {
    PeerCorpus out;
    datasets::GeneratorOptions options;
    options.skeleton = datasets::SkeletonKind::smpl24;
    options.frames = kFrames;
    options.clips = 8;
    options.seed = kSeed;
    options.colliding_fraction = 0.1;
    datasets::GeneratedSource source(options);
    out.skeleton = engine::build_skeleton(source.header().skeleton, out.params);
    engine::FrameBlock block;
    source.read(0, kFrames, block);
    out.rotation = block.local_rotation;
    const auto joints = static_cast<std::size_t>(out.joints());
    out.quat.resize(static_cast<std::size_t>(kFrames) * joints);
    for (std::size_t k = 0; k < out.quat.size(); ++k)
      out.quat[k] = Quat<float>(out.rotation[4 * k], out.rotation[4 * k + 1], out.rotation[4 * k + 2], out.rotation[4 * k + 3]);
    engine::BatchEngine batch(out.params, out.joints(), 256);
    std::vector<engine::FrameStats> stats(static_cast<std::size_t>(kFrames));
    std::vector<std::int64_t> hits(static_cast<std::size_t>(out.skeleton.num_pairs()));
    batch.check(out.skeleton, out.rotation, stats, hits);
    out.collides.resize(stats.size());
    for (std::size_t f = 0; f < stats.size(); ++f) out.collides[f] = stats[f].before.total > 0.0f ? 1 : 0;
    return out;
  }();
  return c;
}

// ---- MuJoCo -------------------------------------------------------------------------------------

std::string mjcf(const engine::Skeleton& skel) {
  std::ostringstream o;
  o.precision(9);
  const auto joints = static_cast<std::size_t>(skel.num_joints);
  std::vector<std::vector<int>> children(joints);
  for (std::size_t j = 1; j < joints; ++j) children[static_cast<std::size_t>(skel.joint_parent[j])].push_back(static_cast<int>(j));
  o << "<mujoco model=\"declash_smpl24\">\n  <option gravity=\"0 0 0\"/>\n  <worldbody>\n";
  // bodies depth first, each closing after its subtree
  auto emit = [&](auto& self, int j) -> void {
    const auto jj = static_cast<std::size_t>(j);
    const float* t = &skel.joint_offset[3 * jj];
    // the root sits at the origin: E does not depend on the root's pose (DESIGN §1.6)
    if (j == 0) o << "<body name=\"b0\" pos=\"0 0 0\">\n";
    else o << "<body name=\"b" << j << "\" pos=\"" << t[0] << ' ' << t[1] << ' ' << t[2] << "\">\n";
    o << "<joint name=\"j" << j << "\" type=\"ball\"/>\n";
    o << "<geom name=\"s" << j << "\" type=\"sphere\" size=\"" << skel.joint_radius[jj]
      << "\" contype=\"0\" conaffinity=\"0\" mass=\"1\"/>\n";
    // bone c = [x_j, x_c] lives in body j, the parent of c
    for (const int c : children[jj]) {
      const float* tc = &skel.joint_offset[3 * static_cast<std::size_t>(c)];
      o << "<geom name=\"c" << c << "\" type=\"capsule\" fromto=\"0 0 0 " << tc[0] << ' ' << tc[1] << ' ' << tc[2]
        << "\" size=\"" << skel.joint_radius[jj] << "\" contype=\"0\" conaffinity=\"0\" mass=\"1\"/>\n";
    }
    for (const int c : children[jj]) self(self, c);
    o << "</body>\n";
  };
  emit(emit, 0);
  o << "  </worldbody>\n  <contact>\n";
  for (const engine::JointPair& p : skel.sphere_pairs)
    o << "    <pair geom1=\"s" << p.i << "\" geom2=\"s" << p.j << "\"/>\n";
  for (const engine::BonePair& p : skel.capsule_pairs)
    o << "    <pair geom1=\"c" << p.m << "\" geom2=\"c" << p.n << "\"/>\n";
  o << "  </contact>\n  <size nconmax=\"4000\" njmax=\"4000\"/>\n</mujoco>\n";
  return o.str();
}

struct MujocoModel {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  std::vector<int> qpos_address;  // [J] first qpos entry of declash joint j's ball joint (wxyz)
  explicit MujocoModel(const engine::Skeleton& skel) {
    // mj_loadXML takes a file: write the MJCF to a private temporary and remove it once loaded
    char path[] = "/tmp/declash_peers_XXXXXX.xml";
    const int fd = mkstemps(path, 4);
    if (fd < 0) return;
    const std::string text = mjcf(skel);
    const bool written = write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    close(fd);
    char error[1000] = "";
    if (written) model = mj_loadXML(path, nullptr, error, sizeof error);
    std::remove(path);
    if (!model) {
      std::fprintf(stderr, "MuJoCo could not load the generated MJCF: %s\n", error);
      return;
    }
    data = mj_makeData(model);
    // MuJoCo numbers joints depth first, declash parents first: find each joint's qpos by name
    for (int j = 0; j < skel.num_joints; ++j) {
      const std::string name = "j" + std::to_string(j);
      qpos_address.push_back(model->jnt_qposadr[mj_name2id(model, mjOBJ_JOINT, name.c_str())]);
    }
  }
  ~MujocoModel() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  // FK and collision of one frame; true when some pair penetrates
  bool collides(const float* rotation) {
    for (std::size_t j = 0; j < qpos_address.size(); ++j)
      for (std::size_t c = 0; c < 4; ++c)
        data->qpos[static_cast<std::size_t>(qpos_address[j]) + c] = static_cast<mjtNum>(rotation[4 * j + c]);
    mj_kinematics(model, data);
    mj_collision(model, data);
    for (int c = 0; c < data->ncon; ++c)
      if (data->contact[c].dist < 0) return true;
    return false;
  }
};

// ---- FCL ----------------------------------------------------------------------------------------

struct FclModel {
  std::vector<std::shared_ptr<fcl::Spheref>> spheres;   // [J]
  std::vector<std::shared_ptr<fcl::Capsulef>> capsules; // [J], bone j (nullptr for the root)
  explicit FclModel(const engine::Skeleton& skel) {
    for (int j = 0; j < skel.num_joints; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      spheres.push_back(std::make_shared<fcl::Spheref>(skel.joint_radius[jj]));
      capsules.push_back(j == 0 ? nullptr
                                : std::make_shared<fcl::Capsulef>(skel.capsule_radius(j), skel.bone_length[jj]));
    }
  }

  // placement of bone j's capsule: centred between its ends, z along the bone
  static fcl::Transform3f bone_pose(const Vec3<float>& a, const Vec3<float>& b) {
    fcl::Transform3f pose = fcl::Transform3f::Identity();
    pose.translation() = 0.5f * (a + b);
    pose.linear() = Quat<float>::FromTwoVectors(Vec3<float>::UnitZ(), b - a).toRotationMatrix();
    return pose;
  }

  bool collides(const engine::Skeleton& skel, const Quat<float>* q, std::vector<Vec3<float>>& x,
                std::vector<Quat<float>>& world) const {
    engine::scalar::forward_kinematics<float>(skel, q, Vec3<float>::Zero(), x.data(), world.data());
    fcl::DistanceRequestf request;
    bool any = false;
    for (const engine::JointPair& p : skel.sphere_pairs) {
      fcl::Transform3f a = fcl::Transform3f::Identity(), b = fcl::Transform3f::Identity();
      a.translation() = x[static_cast<std::size_t>(p.i)];
      b.translation() = x[static_cast<std::size_t>(p.j)];
      fcl::DistanceResultf result;
      fcl::distance(spheres[static_cast<std::size_t>(p.i)].get(), a, spheres[static_cast<std::size_t>(p.j)].get(), b,
                    request, result);
      any = any || result.min_distance <= 0.0f;
    }
    for (const engine::BonePair& p : skel.capsule_pairs) {
      const auto m = static_cast<std::size_t>(p.m), n = static_cast<std::size_t>(p.n);
      const auto pm = static_cast<std::size_t>(skel.joint_parent[m]), pn = static_cast<std::size_t>(skel.joint_parent[n]);
      fcl::DistanceResultf result;
      fcl::distance(capsules[m].get(), bone_pose(x[pm], x[m]), capsules[n].get(), bone_pose(x[pn], x[n]), request,
                    result);
      any = any || result.min_distance <= 0.0f;
    }
    return any;
  }
};

// ---- agreement, computed once ---------------------------------------------------------------------

void report_agreement() {
  static std::once_flag once;
  std::call_once(once, [] {
    const PeerCorpus& c = corpus();
    const auto joints = static_cast<std::size_t>(c.joints());
    MujocoModel mj(c.skeleton);
    FclModel fcl_model(c.skeleton);
    std::vector<Vec3<float>> x(joints);
    std::vector<Quat<float>> world(joints);
    std::int64_t mj_agree = 0, fcl_agree = 0, colliding = 0, fcl_colliding = 0;
    for (std::int64_t f = 0; f < kFrames; ++f) {
      const auto ff = static_cast<std::size_t>(f);
      const bool ours = c.collides[ff] != 0;
      colliding += ours ? 1 : 0;
      if (mj.model) mj_agree += mj.collides(&c.rotation[ff * joints * 4]) == ours ? 1 : 0;
      if (f < kFclFrames) {
        fcl_colliding += ours ? 1 : 0;
        fcl_agree += fcl_model.collides(c.skeleton, &c.quat[ff * joints], x, world) == ours ? 1 : 0;
      }
    }
    std::printf("agreement MuJoCo vs declash on colliding frames: %.3f %% of %lld frames (%lld colliding per declash)\n",
                100.0 * static_cast<double>(mj_agree) / static_cast<double>(kFrames), static_cast<long long>(kFrames),
                static_cast<long long>(colliding));
    std::printf("agreement FCL vs declash on colliding frames: %.3f %% of %lld frames (%lld colliding per declash)\n",
                100.0 * static_cast<double>(fcl_agree) / static_cast<double>(kFclFrames),
                static_cast<long long>(kFclFrames), static_cast<long long>(fcl_colliding));
    std::fflush(stdout);
  });
}

// ---- benchmarks -----------------------------------------------------------------------------------

void bm_mujoco(benchmark::State& st) {
  report_agreement();
  const PeerCorpus& c = corpus();
  MujocoModel mj(c.skeleton);
  if (!mj.model) {
    st.SkipWithError("MuJoCo model did not load");
    return;
  }
  const auto frame_floats = static_cast<std::size_t>(c.joints()) * 4;
  std::int64_t i = 0, hits = 0;
  for (auto _ : st) {
    hits += mj.collides(&c.rotation[static_cast<std::size_t>(i++ % kFrames) * frame_floats]) ? 1 : 0;
    benchmark::DoNotOptimize(hits);
  }
  st.SetItemsProcessed(st.iterations());
}

void bm_fcl(benchmark::State& st) {
  report_agreement();
  const PeerCorpus& c = corpus();
  const auto joints = static_cast<std::size_t>(c.joints());
  FclModel model(c.skeleton);
  std::vector<Vec3<float>> x(joints);
  std::vector<Quat<float>> world(joints);
  std::int64_t i = 0, hits = 0;
  for (auto _ : st) {
    hits += model.collides(c.skeleton, &c.quat[static_cast<std::size_t>(i++ % kFrames) * joints], x, world) ? 1 : 0;
    benchmark::DoNotOptimize(hits);
  }
  st.SetItemsProcessed(st.iterations());
}

void bm_scalar(benchmark::State& st) {
  const PeerCorpus& c = corpus();
  const auto joints = static_cast<std::size_t>(c.joints());
  std::vector<Vec3<float>> x(joints);
  std::vector<Quat<float>> world(joints);
  std::int64_t i = 0;
  for (auto _ : st) {
    engine::scalar::forward_kinematics<float>(c.skeleton, &c.quat[static_cast<std::size_t>(i++ % kFrames) * joints],
                                              Vec3<float>::Zero(), x.data(), world.data());
    benchmark::DoNotOptimize(engine::scalar::energy<float>(c.skeleton, c.params, x.data()));
  }
  st.SetItemsProcessed(st.iterations());
}

void bm_declash(benchmark::State& st) {
  const PeerCorpus& c = corpus();
  engine::BatchEngine batch(c.params, c.joints(), 256);
  constexpr std::int64_t kSlice = 2048;
  const auto frame_floats = static_cast<std::size_t>(c.joints()) * 4;
  std::vector<engine::FrameStats> stats(static_cast<std::size_t>(kSlice));
  std::vector<std::int64_t> hits(static_cast<std::size_t>(c.skeleton.num_pairs()));
  std::int64_t i = 0;
  for (auto _ : st) {
    const auto begin = static_cast<std::size_t>((i++ % (kFrames / kSlice)) * kSlice) * frame_floats;
    batch.check(c.skeleton, {c.rotation.data() + begin, static_cast<std::size_t>(kSlice) * frame_floats}, stats, hits);
    benchmark::DoNotOptimize(stats.data());
  }
  st.SetItemsProcessed(st.iterations() * kSlice);
}

const bool registered = [] {
  benchmark::RegisterBenchmark("peers/smpl24/scalar", bm_scalar);
  benchmark::RegisterBenchmark("peers/smpl24/declash", bm_declash);
  benchmark::RegisterBenchmark("peers/smpl24/mujoco", bm_mujoco);
  benchmark::RegisterBenchmark("peers/smpl24/fcl", bm_fcl);
  return true;
}();

}  // namespace
}  // namespace declash::perf
