#include "datasets/robot_corpus.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "datasets/seeded_random.hpp"
#include "engine/segment_distance.hpp"

namespace declash::datasets {
namespace {

using Vec = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
constexpr double kPi = 3.14159265358979323846;

enum Purpose : std::uint64_t { kTrajectory = 101, kWindows = 102, kPairs = 103 };

Quat quat_of(const std::array<double, 4>& q) { return Quat(q[0], q[1], q[2], q[3]); }

// the range a trajectory uses: the joint's limits, or +-1 rad (a hinge) / 0 (a slide) when it has none
void usable_range(const engine::JointDof& d, double* lo, double* hi) {
  const bool hinge = d.type == engine::DofType::hinge;
  *lo = std::isfinite(d.lower) ? static_cast<double>(d.lower) : (hinge ? -1.0 : 0.0);
  *hi = std::isfinite(d.upper) ? static_cast<double>(d.upper) : (hinge ? 1.0 : 0.0);
  if (hinge && *hi - *lo > 2.0 * kPi) {  // a continuous joint: one turn around the middle
    const double mid = 0.5 * (*lo + *hi);
    *lo = mid - kPi, *hi = mid + kPi;
  }
}

struct Model {
  const engine::SkeletonSpec& spec;
  engine::Skeleton skel;
  std::vector<int> offset;
  int coordinates = 0;
};

// world joint positions of a pose (double; the engine's FK: x_j = x_p + R_p offset_j, R_j = R_p local_j, and
// a slide's child moved by its position along its axis, x_j = x_p + R_p (offset_j + s F axis))
void forward(const Model& m, const Quat& root, const Vec& root_pos, const std::vector<double>& coords, std::vector<Vec>& x) {
  const std::size_t J = m.spec.joint_parent.size();
  std::vector<Quat> r(J);
  x.resize(J);
  r[0] = root;
  x[0] = root_pos;
  for (std::size_t j = 1; j < J; ++j) {
    const int p = m.spec.joint_parent[j];
    const engine::JointDof& d = m.spec.joint_dof[j];
    Vec off(m.spec.joint_offset[3 * j], m.spec.joint_offset[3 * j + 1], m.spec.joint_offset[3 * j + 2]);
    if (d.type == engine::DofType::slide)
      off += coords[static_cast<std::size_t>(m.offset[j])] * (quat_of({d.frame[0], d.frame[1], d.frame[2], d.frame[3]}).normalized() *
                                                              Vec(d.axis[0], d.axis[1], d.axis[2]));
    x[j] = x[static_cast<std::size_t>(p)] + r[static_cast<std::size_t>(p)] * off;
    r[j] = r[static_cast<std::size_t>(p)] * quat_of(engine::joint_local_rotation(m.spec.joint_dof[j], coords.data() + m.offset[j]));
  }
}

struct Shape {
  bool capsule;
  int a, b;  // bones (capsule) or joints (sphere)
};

// surface distance of a pair in a pose (negative: penetrating)
double gap(const Model& m, const Shape& s, const std::vector<Vec>& x) {
  if (!s.capsule) {
    return (x[static_cast<std::size_t>(s.a)] - x[static_cast<std::size_t>(s.b)]).norm() - static_cast<double>(m.skel.joint_radius[static_cast<std::size_t>(s.a)]) -
           static_cast<double>(m.skel.joint_radius[static_cast<std::size_t>(s.b)]);
  }
  const auto& P = m.spec.joint_parent;
  const auto c = engine::closest_segment_segment<double>(x[static_cast<std::size_t>(P[static_cast<std::size_t>(s.a)])], x[static_cast<std::size_t>(s.a)],
                                                         x[static_cast<std::size_t>(P[static_cast<std::size_t>(s.b)])], x[static_cast<std::size_t>(s.b)]);
  return c.distance - static_cast<double>(m.skel.bone_radius[static_cast<std::size_t>(s.a)]) -
         static_cast<double>(m.skel.bone_radius[static_cast<std::size_t>(s.b)]);
}

// the joints whose motion moves one shape relative to the other (on one shape's chain to the root, not
// both): hinges and ball joints
std::vector<int> moving_joints(const Model& m, const Shape& s) {
  const auto& P = m.spec.joint_parent;
  auto chain = [&](int joint) {
    std::vector<int> c;
    for (int j = P[static_cast<std::size_t>(joint)]; j > 0; j = P[static_cast<std::size_t>(j)]) c.push_back(j);
    std::sort(c.begin(), c.end());
    return c;
  };
  const std::vector<int> a = chain(s.a), b = chain(s.b);
  std::vector<int> either;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(either));
  std::vector<int> out;
  for (const int j : either) {
    const engine::DofType t = m.spec.joint_dof[static_cast<std::size_t>(j)].type;
    if (t == engine::DofType::hinge || t == engine::DofType::ball) out.push_back(j);
  }
  return out;
}

// A ball joint's coordinates (w, x, y, z: its turn from its frame) turned by the rotation vector v in its
// own frame, then put back into its cone (the angle clipped, the axis kept) when it has one.
void turn_ball(const engine::JointDof& d, double* q, const Vec& v) {
  const double angle = v.norm();
  Quat r(q[0], q[1], q[2], q[3]);
  if (angle > 0.0) r = r * Quat(Eigen::AngleAxisd(angle, v / angle));
  r.normalize();
  if (r.w() < 0.0) r.coeffs() *= -1.0;
  if (engine::ball_has_cone(d) && 2.0 * std::acos(std::min(1.0, r.w())) > static_cast<double>(d.upper)) {
    const double half = 0.5 * static_cast<double>(d.upper);
    const Vec axis = r.vec().normalized();
    r = Quat(std::cos(half), std::sin(half) * axis.x(), std::sin(half) * axis.y(), std::sin(half) * axis.z());
  }
  q[0] = r.w(), q[1] = r.x(), q[2] = r.y(), q[3] = r.z();
}

// One step of `step` against a joint's part of the gap's gradient (`grad` over the whole gradient's
// `norm`: one angle per hinge, a rotation vector of three per ball), within its range.
void step_joint(const engine::JointDof& d, double* q, const std::array<double, 3>& grad, double norm, double step) {
  if (d.type == engine::DofType::ball) {
    turn_ball(d, q, Vec(-step * grad[0] / norm, -step * grad[1] / norm, -step * grad[2] / norm));
    return;
  }
  double lo, hi;
  usable_range(d, &lo, &hi);
  q[0] = std::clamp(q[0] - step * grad[0] / norm, lo, hi);
}

// projected gradient descent on the chain's hinge angles and ball turns until the pair is `depth` inside;
// returns the gap
double drive_into(const Model& m, const Shape& s, const Quat& root, const Vec& root_pos, double depth, std::vector<double>& coords) {
  const std::vector<int> joints = moving_joints(m, s);
  std::vector<Vec> x;
  forward(m, root, root_pos, coords, x);
  double g = gap(m, s, x);
  if (joints.empty()) return g;
  double step = 0.2;  // radians per unit gradient, adapted
  auto dof = [&](std::size_t k) -> const engine::JointDof& { return m.spec.joint_dof[static_cast<std::size_t>(joints[k])]; };
  auto at = [&](std::vector<double>& c, std::size_t k) { return c.data() + m.offset[static_cast<std::size_t>(joints[k])]; };
  for (int iter = 0; iter < 120 && g > -depth; ++iter) {
    // gap's gradient: per hinge its angle, per ball a turn about each axis of its own frame
    std::vector<std::array<double, 3>> grad(joints.size(), {0.0, 0.0, 0.0});
    double norm = 0.0;
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const bool ball = dof(k).type == engine::DofType::ball;
      for (int axis = 0; axis < (ball ? 3 : 1); ++axis) {
        const double h = 1e-5;
        double* c = at(coords, k);
        const std::array<double, 4> keep{c[0], ball ? c[1] : 0.0, ball ? c[2] : 0.0, ball ? c[3] : 0.0};
        double gaps[2];
        for (int side = 0; side < 2; ++side) {
          const double by = side == 0 ? h : -h;
          if (ball) {
            Quat r(keep[0], keep[1], keep[2], keep[3]);
            r = r * Quat(Eigen::AngleAxisd(by, Vec::Unit(axis)));
            c[0] = r.w(), c[1] = r.x(), c[2] = r.y(), c[3] = r.z();
          } else {
            c[0] = keep[0] + by;
          }
          forward(m, root, root_pos, coords, x);
          gaps[side] = gap(m, s, x);
        }
        for (int i = 0; i < (ball ? 4 : 1); ++i) c[i] = keep[static_cast<std::size_t>(i)];
        grad[k][static_cast<std::size_t>(axis)] = (gaps[0] - gaps[1]) / (2.0 * h);
        norm += grad[k][static_cast<std::size_t>(axis)] * grad[k][static_cast<std::size_t>(axis)];
      }
    }
    if (!(norm > 1e-12)) break;
    norm = std::sqrt(norm);
    std::vector<double> trial = coords;
    double tried = g;
    for (int halve = 0; halve < 8; ++halve) {
      trial = coords;
      for (std::size_t k = 0; k < joints.size(); ++k) step_joint(dof(k), at(trial, k), grad[k], norm, step);
      forward(m, root, root_pos, trial, x);
      tried = gap(m, s, x);
      if (tried < g) break;
      step *= 0.5;
    }
    if (!(tried < g)) break;
    coords = trial;
    g = tried;
    step = std::min(step * 1.5, 0.5);
  }
  return g;
}

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

RobotCorpus generate_robot_corpus(const engine::SkeletonSpec& spec, const RobotCorpusOptions& o) {
  const std::size_t J = spec.joint_parent.size();
  if (J == 0 || spec.joint_dof.size() != J) throw std::invalid_argument("the robot skeleton has no joint degrees of freedom");
  if (o.frames < 1 || o.clips < 1 || o.clips > o.frames) throw std::invalid_argument("need 1 <= clips <= frames");
  if (!(o.colliding_fraction >= 0.0 && o.colliding_fraction <= 1.0)) throw std::invalid_argument("colliding fraction outside [0, 1]");
  if (!(o.fps > 0.0f)) throw std::invalid_argument("fps must be positive");
  const std::string problem = engine::validate_skeleton(spec);
  if (!problem.empty()) throw std::invalid_argument(problem);
  Model m{spec, engine::build_skeleton(spec, engine::Params{}), {}, 0};
  m.offset = engine::coordinate_offsets(spec.joint_dof, &m.coordinates);
  std::vector<Shape> shapes;
  for (const engine::BonePair& p : m.skel.capsule_pairs) shapes.push_back({true, p.m, p.n});
  if (shapes.empty())
    for (const engine::JointPair& p : m.skel.sphere_pairs) shapes.push_back({false, p.i, p.j});

  RobotCorpus out;
  engine::MotionHeader& h = out.data.header;
  h.skeleton = spec;
  h.num_frames = o.frames;
  engine::FrameBlock& f = out.data.frames;
  f.begin = 0;
  f.resize(o.frames, static_cast<int>(J));
  f.joint_position.assign(static_cast<std::size_t>(o.frames) * static_cast<std::size_t>(m.coordinates), 0.0);
  const std::size_t P = static_cast<std::size_t>(m.coordinates);
  const Vec rest(spec.joint_offset[0], spec.joint_offset[1], spec.joint_offset[2]);

  for (int c = 0; c < o.clips; ++c) {
    engine::ClipInfo clip;
    clip.name = "clip_" + std::to_string(c);
    clip.start = o.frames * c / o.clips;
    clip.length = o.frames * (c + 1) / o.clips - clip.start;
    clip.fps = o.fps;
    h.clips.push_back(clip);
    // per joint: two sinusoids around the middle of its range
    struct Wave {
      double center = 0, a1 = 0, w1 = 0, p1 = 0, a2 = 0, w2 = 0, p2 = 0, lo = 0, hi = 0;
      Vec axis = Vec::UnitZ();
    };
    std::vector<Wave> wave(J);
    for (std::size_t j = 1; j < J; ++j) {
      SeededRandom rng(o.seed, kTrajectory, static_cast<std::uint64_t>(c), j);
      Wave& w = wave[j];
      const engine::JointDof& d = spec.joint_dof[j];
      if (d.type == engine::DofType::hinge || d.type == engine::DofType::slide) usable_range(d, &w.lo, &w.hi);
      const double mid = 0.5 * (w.lo + w.hi), half = 0.5 * (w.hi - w.lo);
      w.center = mid + rng.uniform(-0.15, 0.15) * half;
      w.a1 = rng.uniform(0.15, 0.45) * half;
      w.a2 = rng.uniform(0.05, 0.25) * half;
      w.w1 = 2.0 * kPi * rng.uniform(0.15, 0.6);
      w.w2 = 2.0 * kPi * rng.uniform(0.6, 1.6);
      w.p1 = rng.uniform(0.0, 2.0 * kPi);
      w.p2 = rng.uniform(0.0, 2.0 * kPi);
      if (d.type == engine::DofType::ball) {
        w.axis = Vec(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        if (w.axis.norm() < 1e-3) w.axis = Vec::UnitZ();
        w.axis.normalize();
        w.a1 = rng.uniform(0.1, 0.4);
        // a ball with a range swings within 0.8 of its cone
        if (engine::ball_has_cone(d)) w.a1 = std::min(w.a1, 0.8 * static_cast<double>(d.upper));
      }
    }
    SeededRandom root_rng(o.seed, kTrajectory, static_cast<std::uint64_t>(c), 0);
    const double yaw0 = root_rng.uniform(-kPi, kPi), yaw_w = 2.0 * kPi * root_rng.uniform(0.02, 0.08);
    auto pose = [&](std::int64_t t, Quat* root, Vec* root_pos, std::vector<double>& coords) {
      const double s = static_cast<double>(t) / static_cast<double>(o.fps);
      *root = Quat(Eigen::AngleAxisd(yaw0 + 0.3 * std::sin(yaw_w * s), Vec::UnitZ()));
      *root_pos = rest + Vec(0.2 * std::sin(yaw_w * s), 0.2 * std::cos(yaw_w * s) - 0.2, 0.0);
      coords.assign(P, 0.0);
      for (std::size_t j = 1; j < J; ++j) {
        const engine::JointDof& d = spec.joint_dof[j];
        const Wave& w = wave[j];
        double* q = coords.data() + m.offset[j];
        if (d.type == engine::DofType::hinge || d.type == engine::DofType::slide)
          q[0] = std::clamp(w.center + w.a1 * std::sin(w.w1 * s + w.p1) + w.a2 * std::sin(w.w2 * s + w.p2), w.lo, w.hi);
        else if (d.type == engine::DofType::ball) {
          const Quat b(Eigen::AngleAxisd(w.a1 * std::sin(w.w1 * s + w.p1), w.axis));
          q[0] = b.w(), q[1] = b.x(), q[2] = b.y(), q[3] = b.z();
        }
      }
    };
    // the stretches driven into collision: evenly spaced slots with jitter
    const std::int64_t len = std::min<std::int64_t>(std::max<std::int64_t>(std::lround(2.0 * static_cast<double>(o.fps)), 8), clip.length);
    const std::int64_t windows = shapes.empty() ? 0 : std::min<std::int64_t>(clip.length / len,
        static_cast<std::int64_t>(std::lround(o.colliding_fraction * static_cast<double>(clip.length) / static_cast<double>(len))));
    std::vector<RobotCollisionWindow> clip_windows;
    std::vector<std::vector<double>> targets;
    for (std::int64_t k = 0; k < windows; ++k) {
      SeededRandom rng(o.seed, kWindows, static_cast<std::uint64_t>(c), static_cast<std::uint64_t>(k));
      const std::int64_t slot = clip.length / windows;
      RobotCollisionWindow win;
      win.length = len;
      win.start = clip.start + k * slot + rng.integer(0, std::max<std::int64_t>(0, slot - len));
      Quat root;
      Vec root_pos;
      std::vector<double> coords;
      pose(win.start + len / 2 - clip.start, &root, &root_pos, coords);
      // a few candidate pairs; the one driven deepest wins
      std::vector<double> best;
      double best_gap = 1e30;
      for (int attempt = 0; attempt < 4; ++attempt) {
        SeededRandom pick(o.seed, kPairs, static_cast<std::uint64_t>(c) * 1000003u + static_cast<std::uint64_t>(k), static_cast<std::uint64_t>(attempt));
        const Shape& s = shapes[static_cast<std::size_t>(pick.integer(0, static_cast<std::int64_t>(shapes.size()) - 1))];
        std::vector<double> trial = coords;
        const double g = drive_into(m, s, root, root_pos, o.depth, trial);
        if (g < best_gap) {
          best_gap = g;
          best = std::move(trial);
          win.pair = s.capsule ? engine::capsule_name(m.skel, s.a) + " ~ " + engine::capsule_name(m.skel, s.b)
                               : engine::sphere_name(m.skel, s.a) + " ~ " + engine::sphere_name(m.skel, s.b);
        }
        if (g <= -0.5 * o.depth) break;
      }
      win.reached = best_gap;
      clip_windows.push_back(win);
      targets.push_back(std::move(best));
    }
    std::vector<double> coords;
    for (std::int64_t t = 0; t < clip.length; ++t) {
      const std::int64_t g = clip.start + t;
      Quat root;
      Vec root_pos;
      pose(t, &root, &root_pos, coords);
      for (std::size_t k = 0; k < clip_windows.size(); ++k) {
        const RobotCollisionWindow& w = clip_windows[k];
        if (g < w.start || g >= w.start + w.length) continue;
        const double u = w.length > 1 ? static_cast<double>(g - w.start) / static_cast<double>(w.length - 1) : 0.5;
        const double b = smoothstep(u / 0.3) * smoothstep((1.0 - u) / 0.3);  // ramp in, hold, ramp out
        for (std::size_t j = 1; j < J; ++j) {
          const engine::DofType type = spec.joint_dof[j].type;
          double* q = coords.data() + m.offset[j];
          const double* target = targets[k].data() + m.offset[j];
          if (type == engine::DofType::hinge) q[0] = (1.0 - b) * q[0] + b * target[0];
          if (type == engine::DofType::ball) {
            // along the arc between the two turns, which stays within a cone that holds both
            const double side = q[0] * target[0] + q[1] * target[1] + q[2] * target[2] + q[3] * target[3] < 0.0 ? -1.0 : 1.0;
            Quat r((1.0 - b) * q[0] + b * side * target[0], (1.0 - b) * q[1] + b * side * target[1],
                   (1.0 - b) * q[2] + b * side * target[2], (1.0 - b) * q[3] + b * side * target[3]);
            r.normalize();
            q[0] = r.w(), q[1] = r.x(), q[2] = r.y(), q[3] = r.z();
          }
        }
      }
      float* lr = f.local_rotation.data() + static_cast<std::size_t>(g) * J * 4;
      const Quat rn = root.normalized();
      lr[0] = static_cast<float>(rn.w()), lr[1] = static_cast<float>(rn.x()), lr[2] = static_cast<float>(rn.y()), lr[3] = static_cast<float>(rn.z());
      for (std::size_t j = 1; j < J; ++j) {
        const std::array<double, 4> r = engine::joint_local_rotation(spec.joint_dof[j], coords.data() + m.offset[j]);
        for (std::size_t k = 0; k < 4; ++k) lr[4 * j + k] = static_cast<float>(r[k]);
      }
      for (int k = 0; k < 3; ++k) f.root_translation[static_cast<std::size_t>(g) * 3 + static_cast<std::size_t>(k)] = static_cast<float>(root_pos[k]);
      std::copy(coords.begin(), coords.end(), f.joint_position.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(g) * P));
    }
    out.windows.insert(out.windows.end(), clip_windows.begin(), clip_windows.end());
  }
  return out;
}

}  // namespace declash::datasets
