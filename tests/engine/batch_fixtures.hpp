#pragma once
// Helpers shared by the batched-engine tests: a harness that runs one ISA's kernels on one batch, lane
// accessors for the [joint][component][lane] columns, and seeded mixed corpora of frames (clean,
// grazing, deeply colliding) built from tests/reference/test_bodies.hpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "engine/batch_state.hpp"
#include "tests/reference/test_bodies.hpp"

namespace declash::fixtures {

// Runs the kernels of one ISA on a single batch of a skeleton.
struct KernelHarness {
  KernelHarness(const engine::Skeleton& skel, const engine::Params& params, int frames,
                const engine::BatchKernels& k = engine::batch_kernels_baseline(), bool broadphase = true)
      : models(skel.num_joints), states(skel.num_joints, frames), kernels(k),
        model(models.bind(skel, params, broadphase)) {}

  engine::BatchState& state() { return states.state(); }
  std::size_t lanes() { return static_cast<std::size_t>(state().lanes); }
  void gather(const std::vector<float>& rotations, int count) {
    kernels.gather(model, state(), rotations.data(), nullptr, count);
  }
  void fk() { kernels.forward_kinematics(model, state()); }
  void energy(std::int64_t* pair_hits = nullptr) {
    kernels.cull_pairs(model, state(), state().valid, false);
    kernels.energy(model, state(), pair_hits);
  }
  void energy_gradient() {
    kernels.cull_pairs(model, state(), state().valid, false);
    kernels.energy_gradient(model, state());
  }
  float position(int joint, int c, std::size_t f) {
    return state().world_position[(static_cast<std::size_t>(joint) * 3 + static_cast<std::size_t>(c)) * lanes() + f];
  }
  float quat(int joint, int c, std::size_t f) {
    return state().local_q[(static_cast<std::size_t>(joint) * 4 + static_cast<std::size_t>(c)) * lanes() + f];
  }
  float gradient(int joint, int c, std::size_t f) {
    return state().gradient[(static_cast<std::size_t>(joint) * 4 + static_cast<std::size_t>(c)) * lanes() + f];
  }

  engine::BatchModelStore models;
  engine::BatchStateStore states;
  const engine::BatchKernels& kernels;
  const engine::BatchModel& model;
};

// n frames: a quarter plausible (mostly clean), half forced into collision (shallow to deep), a quarter
// uniformly random (heavy collision), interleaved.
inline std::vector<std::vector<Quat<float>>> mixed_frames(const engine::Skeleton& skel, const engine::Params& params,
                                                          std::mt19937& rng, int n) {
  std::vector<std::vector<Quat<float>>> frames;
  for (int f = 0; f < n; ++f) {
    switch (f % 4) {
      case 0: frames.push_back(plausible_pose<float>(skel.num_joints, rng, 0.3)); break;
      case 1: frames.push_back(colliding_pose<float>(skel, params, rng, 0.35, 1)); break;
      case 2: frames.push_back(colliding_pose<float>(skel, params, rng, 0.35, 4)); break;
      default: frames.push_back(random_pose<float>(skel.num_joints, rng)); break;
    }
  }
  return frames;
}

// Float rounding bound (meters) of a distance between two joints of the engine's float FK: twice the
// bound of one joint position. Each level of the chain adds one rotation product and one rotated offset:
// counted generously, 16 roundings of unit roundoff u = 2^-24, each relative to the largest reach of the
// body from its root (bones and radii); the errors of the D levels of the deepest chain add up. A root
// translation of length root_distance (0 in the batched kernels, which work root-relative) adds to the
// size of every coordinate, so to the scale of each rounding.
inline double fk_distance_rounding(const engine::Skeleton& skel, double root_distance = 0.0) {
  std::vector<double> reach(static_cast<std::size_t>(skel.num_joints), 0.0);
  std::vector<int> depth(static_cast<std::size_t>(skel.num_joints), 0);
  double largest_reach = 0.0;
  int deepest = 0;
  for (int j = 1; j < skel.num_joints; ++j) {
    const auto p = static_cast<std::size_t>(skel.joint_parent[static_cast<std::size_t>(j)]);
    const auto at = static_cast<std::size_t>(j);
    reach[at] = reach[p] + double(skel.bone_length[at]) +
                std::max(double(skel.joint_radius[at]), double(skel.bone_radius[at]));
    depth[at] = depth[p] + 1;
    largest_reach = std::max(largest_reach, reach[at]);
    deepest = std::max(deepest, depth[at]);
  }
  return 2.0 * deepest * 16.0 * std::ldexp(1.0, -24) * (largest_reach + root_distance);
}

// Float rounding bound (meters) of sqrt(E) for one pose, E the energy in m^2: sqrt(E) is the Euclidean
// norm of the vector of penetrations, the capsule ones weighted by sqrt(lambda). Each penetration of a
// float path is off by at most delta (the bound of its distance, e.g. fk_distance_rounding; the radii
// are the same floats, and rounding their float sums adds a few u r, far below delta's 16 u per level),
// so the norm is off by at most sqrt(P) max(1, sqrt(lambda)) delta, P the pairs that penetrate with
// every radius grown by delta (any other pair is clear on both paths). Summing P squared terms in float
// adds a relative (P + 2) u to E, half of that to sqrt(E); counted in full.
inline double energy_norm_rounding(const engine::Skeleton& skel, const engine::Params& params,
                                   const std::vector<Quat<double>>& pose, double delta) {
  std::vector<Vec3<double>> x(pose.size());
  std::vector<Quat<double>> world(pose.size());
  engine::scalar::forward_kinematics<double>(skel, pose.data(), Vec3<double>::Zero(), x.data(), world.data());
  engine::Skeleton grown = skel;
  for (float& r : grown.joint_radius) r = static_cast<float>(double(r) + delta);
  for (float& r : grown.bone_radius) r = static_cast<float>(double(r) + delta);  // capsules have their own
  std::vector<std::uint8_t> penetrating;
  engine::scalar::energy<double>(grown, params, x.data(), &penetrating);
  const double pairs = double(std::count(penetrating.begin(), penetrating.end(), 1));
  const double e = engine::scalar::energy<double>(skel, params, x.data()).total;
  const double weight = std::max(1.0, std::sqrt(double(params.lambda)));
  return std::sqrt(pairs) * weight * delta + (pairs + 2.0) * std::ldexp(1.0, -24) * std::sqrt(e);
}

// Largest distance (meters) of any joint from the root over every pose: the lever arm of a rotation.
inline double largest_reach(const engine::Skeleton& skel) {
  std::vector<double> reach(static_cast<std::size_t>(skel.num_joints), 0.0);
  double largest = 0.0;
  for (int j = 1; j < skel.num_joints; ++j) {
    const auto at = static_cast<std::size_t>(j);
    reach[at] = reach[static_cast<std::size_t>(skel.joint_parent[at])] + double(skel.bone_length[at]);
    largest = std::max(largest, reach[at]);
  }
  return largest;
}

// Bytes of a trivially copyable range, for bit-for-bit comparisons.
template <class T>
std::vector<unsigned char> bytes_of(const std::vector<T>& v) {
  std::vector<unsigned char> out(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(out.data(), v.data(), out.size());
  return out;
}

// Every field of every FrameStats, serialised (the struct has padding bytes, which memcmp would read).
inline std::vector<unsigned char> stats_bytes(const std::vector<engine::FrameStats>& stats) {
  std::vector<unsigned char> out;
  auto put = [&out](const void* p, std::size_t size) {
    const auto* b = static_cast<const unsigned char*>(p);
    out.insert(out.end(), b, b + size);
  };
  for (const engine::FrameStats& s : stats) {
    for (const engine::EnergyParts* e : {&s.before, &s.after}) {
      put(&e->sphere, 4);
      put(&e->capsule, 4);
      put(&e->total, 4);
      put(&e->penetration, 4);
    }
    put(&s.steps, 4);
    put(&s.status, 1);
  }
  return out;
}

}  // namespace declash::fixtures
