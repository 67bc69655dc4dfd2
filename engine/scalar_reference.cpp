#include "engine/scalar_reference.hpp"

// The gradient, derived once (DESIGN §1.6).
//
// FK: x_j = x_p + R_p t_j and R_j = R_p R(q_j), with R(q) the rotation of q / |q|.
// Turn joint k by a small body-frame rotation delta: R(q_k) -> R(q_k) R(delta), which is the quaternion
// step dq = q_k (x) (0, delta / 2). Every strict descendant d then moves by dx_d = (R_k delta) x (x_d - x_k),
// so with f_d = dE/dx_d
//   dE = sum_d f_d . ((R_k delta) x (x_d - x_k)) = (R_k delta) . tau_k = delta . (R_k^T tau_k),
//   tau_k = sum over strict descendants d of (x_d - x_k) x f_d.
// Left multiplication by a unit q is orthogonal on R^4, so g . (q (x) (0, delta / 2)) = delta . (R_k^T tau_k)
// for every delta gives g_k = 2 q_k (x) (0, R_k^T tau_k), which is orthogonal to q_k. For a non-unit q the
// chain rule through q / |q| divides that by |q|.
//
// tau_k comes from two bottom-up sums over the subtree of k (k included: its own term cancels),
//   F_k = sum f_d,  M_k = sum x_d x f_d,  tau_k = M_k - x_k x F_k,
// taken with positions relative to the root so that a far-away root translation costs no precision.
//
// Position gradients of one penetrating pair with depth pen = r_a + r_b - dist and energy w pen^2:
// dE/d dist = -2 w pen. For spheres, d dist / d x_i = n = (x_i - x_j) / dist and d dist / d x_j = -n.
// For capsules the closest points c1 = a1 + s u and c2 = a2 + t v are optimal over a box that does not
// depend on the endpoints, so (envelope theorem) d dist / d a1 = (1 - s) n, d dist / d b1 = s n,
// d dist / d a2 = -(1 - t) n, d dist / d b2 = -t n with n = (c1 - c2) / dist.

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/assert.hpp"
#include "engine/segment_distance.hpp"

namespace declash::engine::scalar {
namespace {

template <class T>
Vec3<T> offset_of(const Skeleton& skel, int j) {
  return {T(skel.joint_offset[3 * j]), T(skel.joint_offset[3 * j + 1]), T(skel.joint_offset[3 * j + 2])};
}

template <class T>
Vec4<T> as_wxyz(const Quat<T>& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}

// all pair energies of one frame; when force is given, adds dE/dx_j of every penetrating pair to it
template <class T>
Energy<T> pair_energy(const Skeleton& skel, const Params& params, const Vec3<T>* x,
                      std::vector<std::uint8_t>* pair_penetrating, Vec3<T>* force) {
  Energy<T> out;
  if (pair_penetrating) pair_penetrating->assign(static_cast<std::size_t>(skel.num_pairs()), 0);
  const T lambda = T(params.lambda);
  std::size_t k = 0;

  // spheres: pen = r_i + r_j - |x_i - x_j|
  for (const JointPair& pair : skel.sphere_pairs) {
    const Vec3<T> diff = x[pair.i] - x[pair.j];
    const T dist = diff.norm();
    const T pen = T(skel.joint_radius[pair.i]) + T(skel.joint_radius[pair.j]) - dist;
    if (pen > T(0)) {
      out.sphere += pen * pen;
      out.penetration = std::max(out.penetration, pen);
      if (pair_penetrating) (*pair_penetrating)[k] = 1;
      // coincident centres have no direction to push along: no gradient contribution
      if (force && dist > T(0)) {
        const Vec3<T> push = (T(-2) * pen / dist) * diff;
        force[pair.i] += push;
        force[pair.j] -= push;
      }
    }
    ++k;
  }

  // capsules: pen = r_m + r_n - distance between bones [x_p(m), x_m] and [x_p(n), x_n]
  for (const BonePair& pair : skel.capsule_pairs) {
    const int pm = skel.joint_parent[pair.m];
    const int pn = skel.joint_parent[pair.n];
    const SegmentClosest<T> closest = closest_segment_segment<T>(x[pm], x[pair.m], x[pn], x[pair.n]);
    const T pen = T(skel.capsule_radius(pair.m)) + T(skel.capsule_radius(pair.n)) - closest.distance;
    if (pen > T(0)) {
      out.capsule += pen * pen;
      out.penetration = std::max(out.penetration, pen);
      if (pair_penetrating) (*pair_penetrating)[k] = 1;
      if (force) {
        const Vec3<T> c1 = x[pm] + closest.s * (x[pair.m] - x[pm]);
        const Vec3<T> c2 = x[pn] + closest.t * (x[pair.n] - x[pn]);
        const Vec3<T> diff = c1 - c2;
        const T dist = diff.norm();
        // intersecting centre lines (distance 0) have no direction: no gradient contribution
        if (dist > T(0)) {
          const Vec3<T> push = (T(-2) * lambda * pen / dist) * diff;
          force[pm] += (T(1) - closest.s) * push;
          force[pair.m] += closest.s * push;
          force[pn] -= (T(1) - closest.t) * push;
          force[pair.n] -= closest.t * push;
        }
      }
    }
    ++k;
  }
  out.total = out.sphere + lambda * out.capsule;
  return out;
}

// float parts of a double energy; a positive energy never rounds to 0, so "clean" means the same in both
EnergyParts to_parts(const Energy<double>& e) {
  auto narrow = [](double v) {
    const float f = static_cast<float>(v);
    return (v > 0.0 && f == 0.0f) ? std::numeric_limits<float>::denorm_min() : f;
  };
  return {narrow(e.sphere), narrow(e.capsule), narrow(e.total), narrow(e.penetration)};
}

// A robot joint's part of the gradient (engine/joint_dof.hpp), as the batch kernels take it
// (engine/joint_constraints_batch.cpp): along a hinge's circle q = c F + s A only, none for a fixed joint.
template <class T>
void constrain_to_joints(const Skeleton& skel, const Quat<T>* local_rotation, Vec4<T>* gradient) {
  for (int k = 1; k < skel.num_joints; ++k) {
    const JointDof& d = skel.joint_dof[static_cast<std::size_t>(k)];
    const JointMotion motion = joint_motion(d);
    if (motion == kMotionNone) gradient[k].setZero();
    if (motion != kMotionHinge) continue;
    float h[kJointFloats];
    joint_constants(d, h);
    const Vec4<T> f = Vec4<float>(h[kHingeF], h[kHingeF + 1], h[kHingeF + 2], h[kHingeF + 3]).template cast<T>();
    const Vec4<T> a = Vec4<float>(h[kHingeA], h[kHingeA + 1], h[kHingeA + 2], h[kHingeA + 3]).template cast<T>();
    const Vec4<T> q = as_wxyz(local_rotation[k]);
    const T c = f.dot(q), s = a.dot(q);
    const T norm = std::sqrt(c * c + s * s);
    const Vec4<T> t = norm > T(0) ? Vec4<T>((c * a - s * f) / norm) : Vec4<T>::Zero();
    gradient[k] = gradient[k].dot(t) * t;
  }
}

// Puts q back on its joint: a hinge's on its circle and within range, a ball's within its cone, a fixed
// joint's at its frame (the double-precision twin of the batch kernels' project_joints).
void project_to_joints(const Skeleton& skel, Quat<double>* q) {
  for (int k = 1; k < skel.num_joints; ++k) {
    const JointDof& d = skel.joint_dof[static_cast<std::size_t>(k)];
    const JointMotion motion = joint_motion(d);
    if (motion == kMotionFree) continue;
    float h[kJointFloats];
    joint_constants(d, h);
    const Vec4<double> f = Vec4<float>(h[kHingeF], h[kHingeF + 1], h[kHingeF + 2], h[kHingeF + 3]).cast<double>();
    const Vec4<double> a = Vec4<float>(h[kHingeA], h[kHingeA + 1], h[kHingeA + 2], h[kHingeA + 3]).cast<double>();
    if (motion == kMotionNone) {
      q[k] = Quat<double>(f[0], f[1], f[2], f[3]);
      continue;
    }
    if (motion == kMotionCone) {
      // r = F^-1 q turned no further than the cone's angle, about its own axis, on q's side
      const Quat<double> frame(f[0], f[1], f[2], f[3]);
      const Quat<double> r = frame.conjugate() * q[k];
      const double sign = r.w() < 0.0 ? -1.0 : 1.0;
      const double axis = r.vec().norm();
      if (sign * r.w() < double(h[kConeCosHalf]) * std::sqrt(r.w() * r.w() + axis * axis)) {
        const Eigen::Vector3d v = r.vec() * (double(h[kConeSinHalf]) / axis);
        q[k] = frame * Quat<double>(sign * double(h[kConeCosHalf]), v.x(), v.y(), v.z());
      }
      continue;
    }
    const Vec4<double> v = as_wxyz(q[k]);
    double c = f.dot(v), s = a.dot(v);
    const double norm = std::sqrt(c * c + s * s);
    c = norm > 0.0 ? c / norm : 1.0;
    s = norm > 0.0 ? s / norm : 0.0;
    if (h[kHingeLimited] != 0.0f) {
      const double cm = h[kHingeCentre], sm = h[kHingeCentre + 1];
      const double sign = c * cm + s * sm < 0.0 ? -1.0 : 1.0;
      if (sign * (c * cm + s * sm) < double(h[kHingeCosHalfWidth])) {
        const bool above = sign * (s * cm - c * sm) > 0.0;
        c = sign * double(above ? h[kHingeUpper] : h[kHingeLower]);
        s = sign * double(above ? h[kHingeUpper + 1] : h[kHingeLower + 1]);
      }
    }
    const Vec4<double> out = c * f + s * a;
    q[k] = Quat<double>(out[0], out[1], out[2], out[3]);
  }
}

// A slide joint's chart (engine/joint_dof.hpp) in precision T: q = cos(psi) F + sin(psi) A stands for the
// position s = L (A . q) / (F . q) along `direction` = F axis, in the parent's frame.
template <class T>
struct SlideChart {
  Quat<T> frame;
  Vec4<T> f, a;
  Vec3<T> direction;
  explicit SlideChart(const JointDof& d) {
    frame = Quat<T>(T(d.frame[0]), T(d.frame[1]), T(d.frame[2]), T(d.frame[3])).normalized();
    const Vec3<T> axis(T(d.axis[0]), T(d.axis[1]), T(d.axis[2]));
    f = as_wxyz(frame);
    a = as_wxyz(frame * Quat<T>(T(0), axis.x(), axis.y(), axis.z()));
    direction = frame * axis;
  }
  T position(const Quat<T>& q) const { return T(kSlideChartLength) * a.dot(as_wxyz(q)) / f.dot(as_wxyz(q)); }
};

bool is_slide(const Skeleton& skel, int j) {
  return !skel.joint_dof.empty() && skel.joint_dof[static_cast<std::size_t>(j)].type == DofType::slide;
}

}  // namespace

template <class T>
void forward_kinematics(const Skeleton& skel, const Quat<T>* local_rotation, const Vec3<T>& root_translation,
                        Vec3<T>* world_position, Quat<T>* world_rotation) {
  DECLASH_ASSERT(skel.num_joints > 0);
  // R(q) is the rotation of q / |q|: quaternions inside the validity tolerance still rotate rigidly
  world_rotation[0] = local_rotation[0].normalized();
  world_position[0] = root_translation;
  for (int j = 1; j < skel.num_joints; ++j) {
    const int p = skel.joint_parent[j];
    if (is_slide(skel, j)) {
      // the slot is the slide's chart: its rotation is the frame, its position a travel along the axis
      const SlideChart<T> chart(skel.joint_dof[static_cast<std::size_t>(j)]);
      world_position[j] =
          world_position[p] + world_rotation[p] * (offset_of<T>(skel, j) + chart.position(local_rotation[j]) * chart.direction);
      world_rotation[j] = world_rotation[p] * chart.frame;
      continue;
    }
    world_position[j] = world_position[p] + world_rotation[p] * offset_of<T>(skel, j);
    world_rotation[j] = world_rotation[p] * local_rotation[j].normalized();
  }
}

template <class T>
Energy<T> energy(const Skeleton& skel, const Params& params, const Vec3<T>* world_position,
                 std::vector<std::uint8_t>* pair_penetrating) {
  return pair_energy<T>(skel, params, world_position, pair_penetrating, nullptr);
}

template <class T>
Energy<T> energy_and_gradient(const Skeleton& skel, const Params& params, const Quat<T>* local_rotation,
                              Vec4<T>* gradient) {
  const auto joints = static_cast<std::size_t>(skel.num_joints);
  std::vector<Vec3<T>> x(joints);
  std::vector<Quat<T>> world_rotation(joints);
  // E does not depend on the root translation (DESIGN §1.6): put the root at the origin
  forward_kinematics<T>(skel, local_rotation, Vec3<T>::Zero(), x.data(), world_rotation.data());

  // position gradients f_j = dE/dx_j
  std::vector<Vec3<T>> force_sum(joints, Vec3<T>::Zero());
  const Energy<T> out = pair_energy<T>(skel, params, x.data(), nullptr, force_sum.data());

  // bottom-up subtree sums F_k and M_k (children have larger indices than their parents)
  std::vector<Vec3<T>> moment_sum(joints);
  for (std::size_t j = 0; j < joints; ++j) moment_sum[j] = x[j].cross(force_sum[j]);
  for (int j = skel.num_joints - 1; j > 0; --j) {
    const int p = skel.joint_parent[j];
    force_sum[p] += force_sum[j];
    moment_sum[p] += moment_sum[j];
  }

  // g_k = 2 q_k (x) (0, R_k^T tau_k) / |q_k|, projected onto the tangent space of q_k
  gradient[0] = Vec4<T>::Zero();
  for (int k = 1; k < skel.num_joints; ++k) {
    const Vec3<T> tau = moment_sum[k] - x[k].cross(force_sum[k]);
    const Vec3<T> body_tau = world_rotation[k].conjugate() * tau;
    const T norm = local_rotation[k].norm();
    const Quat<T> unit = local_rotation[k].normalized();
    const Quat<T> g = unit * Quat<T>(T(0), body_tau.x(), body_tau.y(), body_tau.z());
    Vec4<T> grad = (T(2) / norm) * as_wxyz(g);
    const Vec4<T> q = as_wxyz(unit);
    grad -= q.dot(grad) * q;
    gradient[k] = grad;
  }
  if (!skel.joint_dof.empty()) constrain_to_joints(skel, local_rotation, gradient);
  // a slide moves its subtree along R_p F axis: dE/ds = that . F_k, and along the chart's unit tangent
  // t = c A - s F the position moves L / c^2 per unit
  for (int k = 1; k < skel.num_joints; ++k) {
    if (!is_slide(skel, k)) continue;
    const SlideChart<T> chart(skel.joint_dof[static_cast<std::size_t>(k)]);
    const Vec4<T> q = as_wxyz(local_rotation[k]);
    T c = chart.f.dot(q), s = chart.a.dot(q);
    const T norm = std::sqrt(c * c + s * s);
    c /= norm;
    s /= norm;
    const T pull = (world_rotation[skel.joint_parent[k]] * chart.direction).dot(force_sum[k]);
    gradient[k] = (pull * T(kSlideChartLength) / (c * c)) * (c * chart.a - s * chart.f);
  }
  return out;
}

FrameStats repair_seed(const Skeleton& skel, const Params& params, Quat<float>* local_rotation) {
  const auto joints = static_cast<std::size_t>(skel.num_joints);
  FrameStats stats;

  // the whole descent runs in double on a double copy; the frame is rounded to float once, at the end
  std::vector<Quat<double>> q(joints);
  for (std::size_t j = 0; j < joints; ++j) q[j] = local_rotation[j].cast<double>();
  std::vector<Vec4<double>> gradient(joints);

  Energy<double> e = energy_and_gradient<double>(skel, params, q.data(), gradient.data());
  stats.before = to_parts(e);
  if (e.total == 0.0) {
    // clean: the frame is not touched at all
    stats.after = stats.before;
    stats.status = FrameStatus::clean;
    return stats;
  }

  // q <- normalize(q - eta g) on the non-root joints, until the step budget is spent or E is exactly 0
  const double eta = double(params.step_size);
  int steps = 0;
  while (steps < params.steps && e.total > 0.0) {
    for (std::size_t j = 1; j < joints; ++j) {
      const Vec4<double> next = (as_wxyz(q[j]) - eta * gradient[j]).normalized();
      q[j] = Quat<double>(next[0], next[1], next[2], next[3]);
    }
    if (!skel.joint_dof.empty()) project_to_joints(skel, q.data());
    ++steps;
    e = energy_and_gradient<double>(skel, params, q.data(), gradient.data());
  }

  // write back the non-root joints; the root quaternion keeps its bits
  for (std::size_t j = 1; j < joints; ++j) local_rotation[j] = q[j].cast<float>();

  // the after energy describes the float frame that is returned
  std::vector<Quat<double>> written(joints);
  for (std::size_t j = 0; j < joints; ++j) written[j] = local_rotation[j].cast<double>();
  std::vector<Vec3<double>> x(joints);
  std::vector<Quat<double>> world_rotation(joints);
  forward_kinematics<double>(skel, written.data(), Vec3<double>::Zero(), x.data(), world_rotation.data());
  stats.after = to_parts(energy<double>(skel, params, x.data()));
  stats.steps = steps;
  stats.status = classify(stats.before, stats.after, params.tolerance);
  return stats;
}

FrameStatus classify(const EnergyParts& before, const EnergyParts& after, float tolerance) {
  if (before.total == 0.0f) return FrameStatus::clean;
  if (after.penetration <= tolerance) return FrameStatus::repaired;
  if (after.total < before.total) return FrameStatus::reduced;
  return FrameStatus::unchanged;
}

// float and double are the two precisions the engine and its tests use
template void forward_kinematics<float>(const Skeleton&, const Quat<float>*, const Vec3<float>&, Vec3<float>*,
                                        Quat<float>*);
template void forward_kinematics<double>(const Skeleton&, const Quat<double>*, const Vec3<double>&,
                                         Vec3<double>*, Quat<double>*);
template Energy<float> energy<float>(const Skeleton&, const Params&, const Vec3<float>*,
                                     std::vector<std::uint8_t>*);
template Energy<double> energy<double>(const Skeleton&, const Params&, const Vec3<double>*,
                                       std::vector<std::uint8_t>*);
template Energy<float> energy_and_gradient<float>(const Skeleton&, const Params&, const Quat<float>*,
                                                  Vec4<float>*);
template Energy<double> energy_and_gradient<double>(const Skeleton&, const Params&, const Quat<double>*,
                                                    Vec4<double>*);

}  // namespace declash::engine::scalar
