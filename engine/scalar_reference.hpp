#pragma once
// The plain scalar reference path, written for clarity rather than speed: one frame at a time, in
// float or double. Tests hold the batched SoA path to it, and it defines what the engine computes.
//
// Conventions: local_rotation[j] is joint j's unit quaternion relative to its parent; world_position
// and world_rotation are the translation and rotation of T_j (DESIGN §1.1). Gradients are [J] 4-vectors
// in (w, x, y, z) order, already projected onto the tangent space of each q (g - (q.g) q); the root's is 0.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "engine/frame_stats.hpp"
#include "engine/params.hpp"
#include "engine/skeleton.hpp"

namespace declash::engine::scalar {

template <class T> using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T> using Vec4 = Eigen::Matrix<T, 4, 1>;  // (w, x, y, z)
template <class T> using Quat = Eigen::Quaternion<T>;

// T_j = T_parent * [R(q_j) t_j], T_0 = [R(q_0) root_translation]; t_j from skel.joint_offset.
template <class T>
void forward_kinematics(const Skeleton& skel, const Quat<T>* local_rotation, const Vec3<T>& root_translation,
                        Vec3<T>* world_position, Quat<T>* world_rotation);

template <class T>
struct Energy {
  T sphere = 0;       // sum over sphere pairs of max(0, r_i + r_j - |x_i - x_j|)^2
  T capsule = 0;      // sum over capsule pairs of max(0, r_m + r_n - d_mn)^2
  T total = 0;        // sphere + lambda * capsule
  T penetration = 0;  // deepest single penetration over all pairs, meters
};

// Energy of one frame from world positions. If pair_penetrating is given it is resized to
// skel.num_pairs() and set to 1 for each pair that penetrates (sphere pairs first, then capsule pairs).
template <class T>
Energy<T> energy(const Skeleton& skel, const Params& params, const Vec3<T>* world_position,
                 std::vector<std::uint8_t>* pair_penetrating = nullptr);

// Energy and its analytic gradient with respect to every local quaternion (reverse mode through FK).
// gradient has J entries, projected onto each q's tangent space; gradient[0] (the root) is zero.
template <class T>
Energy<T> energy_and_gradient(const Skeleton& skel, const Params& params, const Quat<T>* local_rotation,
                              Vec4<T>* gradient);

// The seed repair of one frame in place (DESIGN §1.6): Riemannian gradient descent on the non-root
// quaternions, params.steps steps of size params.step_size unless E reaches 0. Clean frames are not
// touched; the root is never changed. Returns before/after energies, steps and status.
// Internally everything runs in double on a double copy of the frame, rounded to float once at the end;
// `after` is the energy of the returned float frame. FK uses R(q / |q|), so slightly non-unit input is rigid.
FrameStats repair_seed(const Skeleton& skel, const Params& params, Quat<float>* local_rotation);

// Status from before/after energies and the tolerance (DESIGN §1.6); shared by every path.
FrameStatus classify(const EnergyParts& before, const EnergyParts& after, float tolerance);

}  // namespace declash::engine::scalar
