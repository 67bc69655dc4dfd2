#include "engine/rigid_pairs.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "engine/scalar_reference.hpp"
#include "engine/segment_distance.hpp"

namespace declash::engine {

PairDistanceRange::PairDistanceRange(const Skeleton& skel)
    : PairDistanceRange(skel, std::numeric_limits<double>::infinity()) {}

PairDistanceRange::PairDistanceRange(const Skeleton& skel, double moving_after)
    : skel_(skel),
      min_(static_cast<std::size_t>(skel.num_pairs()), std::numeric_limits<double>::infinity()),
      max_(static_cast<std::size_t>(skel.num_pairs()), -std::numeric_limits<double>::infinity()),
      moving_after_(moving_after),
      still_(static_cast<std::size_t>(skel.num_pairs())) {
  std::iota(still_.begin(), still_.end(), 0);
}

void PairDistanceRange::add_frame(const float* q) {
  const auto joints = static_cast<std::size_t>(skel_.num_joints);
  std::vector<scalar::Quat<double>> local(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    const scalar::Quat<double> r(q[4 * j], q[4 * j + 1], q[4 * j + 2], q[4 * j + 3]);
    const double norm = r.norm();
    if (!std::isfinite(norm) || norm < 0.5 || norm > 1.5) return;  // not a rotation: this frame says nothing
    local[j] = r.normalized();
  }
  std::vector<scalar::Vec3<double>> x(joints);
  std::vector<scalar::Quat<double>> world(joints);
  scalar::forward_kinematics<double>(skel_, local.data(), scalar::Vec3<double>::Zero(), x.data(), world.data());
  const std::size_t spheres = skel_.sphere_pairs.size();
  std::size_t kept = 0;
  for (const std::int32_t pair : still_) {
    const auto k = static_cast<std::size_t>(pair);
    double d;
    if (k < spheres) {
      const JointPair p = skel_.sphere_pairs[k];
      d = (x[p.i] - x[p.j]).norm();
    } else {
      const BonePair p = skel_.capsule_pairs[k - spheres];
      d = closest_segment_segment<double>(x[skel_.joint_parent[p.m]], x[p.m], x[skel_.joint_parent[p.n]], x[p.n]).distance;
    }
    min_[k] = std::min(min_[k], d);
    max_[k] = std::max(max_[k], d);
    if (max_[k] - min_[k] <= moving_after_) still_[kept++] = pair;
  }
  still_.resize(kept);
  ++frames_;
}

int PairDistanceRange::moving_pairs(double tolerance) const {
  int n = 0;
  for (std::size_t k = 0; k < min_.size(); ++k) n += max_[k] - min_[k] > tolerance ? 1 : 0;
  return n;
}

std::vector<PairPattern> PairDistanceRange::rigid_pairs(double tolerance) const {
  std::vector<PairPattern> out;
  if (frames_ < 2) return out;  // one pose cannot show that a distance does not change
  const std::size_t spheres = skel_.sphere_pairs.size();
  for (std::size_t k = 0; k < min_.size(); ++k) {
    double reach;
    PairPattern p;
    if (k < spheres) {
      const JointPair s = skel_.sphere_pairs[k];
      reach = double(skel_.joint_radius[s.i]) + double(skel_.joint_radius[s.j]);
      p.a = sphere_name(skel_, s.i);
      p.b = sphere_name(skel_, s.j);
    } else {
      const BonePair c = skel_.capsule_pairs[k - spheres];
      reach = double(skel_.capsule_radius(c.m)) + double(skel_.capsule_radius(c.n));
      p.a = capsule_name(skel_, c.m);
      p.b = capsule_name(skel_, c.n);
    }
    if (max_[k] - min_[k] > tolerance || !(max_[k] < reach)) continue;
    char why[96];
    std::snprintf(why, sizeof(why), "rigid: distance %.1f mm, varies %.2f mm over %lld frames", 1e3 * min_[k],
                  1e3 * (max_[k] - min_[k]), static_cast<long long>(frames_));
    p.why = why;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace declash::engine
