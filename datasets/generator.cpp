#include "datasets/generator.hpp"

// How a frame is made: frame -> clip (binary search in the clip table) -> time t = local / fps ->
// base pose from the clip's seeded sinusoids -> collision window of its cell (drawn from a counter-based
// stream keyed by (seed, clip, cell)) -> inside a window, the joints of the collision's body parts slerp
// towards the target pose by a smoothstep blend. Nothing depends on other frames, so any split of reads
// gives the same bytes.
//
// Depth control: each kind's target family collision_target(kind, u) is evaluated once per source with
// the scalar reference energy at kCalibrationSteps + 1 intensities; a window's depth picks its u by
// linear interpolation on the first rise of that table. The target freezes every joint between the two
// colliding limbs, so the targeted contact has that depth whatever the rest of the body does.
//
// Counting: inside the ramps the limbs are between the collision-free motion and the target, and the
// contact starts late in the blend (most depths are shallow), so most ramp frames stay clean. Each
// window is made two ramps longer than its share of the cell; measured on 9000-frame corpora, the
// colliding fraction then lands within 0.02 of the request on both skeletons.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "datasets/seeded_random.hpp"
#include "engine/assert.hpp"
#include "engine/portable_math.hpp"
#include "engine/scalar_reference.hpp"

namespace declash::datasets {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr std::uint64_t kClipStream = 0x636c697073ull;    // "clips"
constexpr std::uint64_t kCellStream = 0x63656c6c73ull;    // "cells"
constexpr std::uint64_t kWindowStream = 0x77696e646full;  // "windo"

std::string clip_name(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "synthetic_%04d", k);
  return name;
}

double smoothstep(double x) { return x * x * (3.0 - 2.0 * x); }

}  // namespace

GeneratedSource::GeneratedSource(const GeneratorOptions& options)
    : options_(options), rig_(make_rig(options.skeleton)) {
  if (options.clips < 1) throw std::invalid_argument("generator: clips must be >= 1");
  if (options.frames < options.clips)
    throw std::invalid_argument("generator: frames (" + std::to_string(options.frames) +
                                ") must be >= clips (" + std::to_string(options.clips) + ")");
  if (!(options.colliding_fraction >= 0.0 && options.colliding_fraction <= 1.0))
    throw std::invalid_argument("generator: colliding_fraction must be in [0, 1]");
  if (!(options.fps > 0.0f && std::isfinite(options.fps)))
    throw std::invalid_argument("generator: fps must be finite and > 0");
  if (!(options.min_depth >= kLowestDepth && options.min_depth <= options.max_depth && options.max_depth <= kMaxDepth))
    throw std::invalid_argument("generator: depths must satisfy " + std::to_string(kLowestDepth) +
                                " <= min <= max <= " + std::to_string(kMaxDepth) + " m");

  header_.skeleton = skeleton_spec(options.skeleton);
  header_.num_frames = options.frames;
  skeleton_ = engine::build_skeleton(header_.skeleton, engine::Params{});
  DECLASH_ASSERT(skeleton_.num_joints == rig_.num_joints);

  // clip lengths: one frame each, the rest shared by seeded weights in [0.75, 1.25], cut by prefix sums
  const int clips = options.clips;
  std::vector<double> weight(static_cast<std::size_t>(clips));
  double total = 0.0;
  for (int k = 0; k < clips; ++k) {
    SeededRandom rng(options.seed, kClipStream, static_cast<std::uint64_t>(k));
    weight[k] = rng.uniform(0.75, 1.25);
    total += weight[k];
  }
  const std::int64_t extra = options.frames - clips;
  double prefix = 0.0;
  std::int64_t start = 0;
  for (int k = 0; k < clips; ++k) {
    prefix += weight[k];
    const std::int64_t end = k + 1 == clips ? options.frames
                                            : k + 1 + static_cast<std::int64_t>(std::floor(
                                                          static_cast<double>(extra) * prefix / total));
    engine::ClipInfo clip;
    clip.name = clip_name(k);
    clip.start = start;
    clip.length = end - start;
    clip.fps = options.fps;
    header_.clips.push_back(clip);
    start = end;
  }

  // per-clip motion and cell length (5 to 10 seconds)
  const double fps = static_cast<double>(options.fps);
  clip_motion_.reserve(static_cast<std::size_t>(clips));
  clip_cell_.reserve(static_cast<std::size_t>(clips));
  for (int k = 0; k < clips; ++k) {
    clip_motion_.push_back(random_clip_motion(options.seed, k));
    SeededRandom rng(options.seed, kCellStream, static_cast<std::uint64_t>(k));
    const auto lo = std::max<std::int64_t>(16, std::llround(5.0 * fps));
    const auto hi = std::max<std::int64_t>(lo, std::llround(10.0 * fps));
    clip_cell_.push_back(rng.integer(lo, hi));
  }
  ramp_frames_ = std::max<std::int64_t>(2, std::llround(0.4 * fps));
  calibrate();
}

void GeneratedSource::calibrate() {
  kind_depth_.assign(kCollisionKindCount, {});
  kind_max_depth_.assign(kCollisionKindCount, 0.0);
  const int joints = rig_.num_joints;
  std::vector<Quaterniond> local(static_cast<std::size_t>(joints));
  std::vector<Quaterniond> world(static_cast<std::size_t>(joints));
  std::vector<Vector3d> position(static_cast<std::size_t>(joints));
  const Vector3d root = rig_.standing_height * rig_.up;
  for (int k = 0; k < kCollisionKindCount; ++k) {
    const auto kind = static_cast<CollisionKind>(k);
    std::vector<double>& depth = kind_depth_[k];
    depth.resize(kCalibrationSteps + 1);
    for (int i = 0; i <= kCalibrationSteps; ++i) {
      pose_from_angles(rig_, collision_target(kind, double(i) / kCalibrationSteps), local.data());
      engine::scalar::forward_kinematics<double>(skeleton_, local.data(), root, position.data(), world.data());
      depth[i] = engine::scalar::energy<double>(skeleton_, engine::Params{}, position.data()).penetration;
    }
    // the usable range is the first rise of the table
    double peak = 0.0;
    for (int i = 0; i <= kCalibrationSteps && depth[i] >= peak; ++i) peak = depth[i];
    kind_max_depth_[k] = peak;
    // with the default depths the second test is implied by the first (0.9 * 2 kMinDepth > kMinDepth)
    if (peak >= 2.0 * kMinDepth && 0.9 * peak >= options_.min_depth) kinds_.push_back(kind);
  }
  if (kinds_.empty())
    throw std::invalid_argument("generator: no collision kind reaches a depth of " +
                                std::to_string(options_.min_depth) + " m on this skeleton");
}

double GeneratedSource::intensity_for_depth(CollisionKind kind, double target) const {
  const std::vector<double>& depth = kind_depth_[static_cast<int>(kind)];
  for (int i = 1; i <= kCalibrationSteps; ++i) {
    if (depth[i] >= target) {
      const double span = depth[i] - depth[i - 1];
      const double frac = span > 0.0 ? std::clamp((target - depth[i - 1]) / span, 0.0, 1.0) : 1.0;
      return (i - 1 + frac) / kCalibrationSteps;
    }
  }
  return 1.0;
}

int GeneratedSource::clip_of(std::int64_t frame) const {
  const auto it = std::upper_bound(header_.clips.begin(), header_.clips.end(), frame,
                                   [](std::int64_t f, const engine::ClipInfo& c) { return f < c.start; });
  return static_cast<int>(it - header_.clips.begin()) - 1;
}

GeneratedSource::Window GeneratedSource::window_of_cell(int clip, std::int64_t cell) const {
  Window w;
  const std::int64_t cell_length = clip_cell_[clip];
  const std::int64_t cell_begin = cell * cell_length;
  const std::int64_t in_cell = std::min(cell_length, header_.clips[clip].length - cell_begin);
  const auto share = static_cast<std::int64_t>(std::llround(options_.colliding_fraction * double(in_cell)));
  if (share == 0) return w;

  // two extra ramps: the ramps collide only in part (see the top of the file)
  SeededRandom rng(options_.seed, kWindowStream, static_cast<std::uint64_t>(clip), static_cast<std::uint64_t>(cell));
  w.length = std::min(in_cell, share + 2 * ramp_frames_);
  w.begin = cell_begin + rng.integer(0, in_cell - w.length);
  w.kind = kinds_[static_cast<std::size_t>(rng.integer(0, static_cast<std::int64_t>(kinds_.size()) - 1))];
  // depth log-uniform between min_depth and what the kind reaches (at most max_depth)
  const double shallowest = options_.min_depth;
  const double deepest = std::max(shallowest, std::min(options_.max_depth, 0.9 * max_depth(w.kind)));
  w.depth = shallowest * engine::portable::exp(rng.uniform() * engine::portable::log(deepest / shallowest));
  w.intensity = intensity_for_depth(w.kind, w.depth);
  return w;
}

double GeneratedSource::blend_at(const Window& w, std::int64_t local) const {
  const std::int64_t k = local - w.begin;
  if (w.length == 0 || k < 0 || k >= w.length) return 0.0;
  // smoothstep up over the first ramp_frames_ frames and down over the last, 1 in between
  const std::int64_t from_edge = std::min(k + 1, w.length - k);
  if (from_edge > ramp_frames_) return 1.0;
  return smoothstep(double(from_edge) / double(ramp_frames_ + 1));
}

void GeneratedSource::write_frame(int clip, std::int64_t local, const Window& window, float* rotation,
                                  float* root) const {
  const int joints = rig_.num_joints;
  const ClipMotion& motion = clip_motion_[clip];
  const double t = double(local) / double(options_.fps);
  // fixed-size scratch: both skeletons have at most 25 joints
  Quaterniond pose[32];
  Quaterniond target[32];
  DECLASH_ASSERT(joints <= 32);
  pose_from_angles(rig_, base_angles(motion, t), pose);

  const double blend = blend_at(window, local);
  if (blend > 0.0) {
    pose_from_angles(rig_, collision_target(window.kind, window.intensity), target);
    const unsigned parts = collision_parts(window.kind);
    for (int j = 1; j < joints; ++j)
      if ((parts >> rig_.joint_part[j]) & 1u) pose[j] = slerp(pose[j], target[j], blend);
  }
  Vector3d translation;
  root_pose(rig_, motion, t, pose[0], translation);

  for (int j = 0; j < joints; ++j) {
    const Quaterniond q = pose[j].normalized();
    rotation[4 * j + 0] = static_cast<float>(q.w());
    rotation[4 * j + 1] = static_cast<float>(q.x());
    rotation[4 * j + 2] = static_cast<float>(q.y());
    rotation[4 * j + 3] = static_cast<float>(q.z());
  }
  for (int c = 0; c < 3; ++c) root[c] = static_cast<float>(translation[c]);
}

void GeneratedSource::read(std::int64_t begin, std::int64_t count, engine::FrameBlock& out) {
  DECLASH_ASSERT(begin >= 0 && count >= 0 && begin + count <= header_.num_frames);
  const int joints = rig_.num_joints;
  out.begin = begin;
  out.resize(count, joints);
  if (count == 0) return;

  int clip = clip_of(begin);
  std::int64_t cached_cell = -1;
  Window window;
  for (std::int64_t f = begin; f < begin + count; ++f) {
    while (f >= header_.clips[clip].start + header_.clips[clip].length) {
      ++clip;
      cached_cell = -1;
    }
    const std::int64_t local = f - header_.clips[clip].start;
    const std::int64_t cell = local / clip_cell_[clip];
    if (cell != cached_cell) {
      window = window_of_cell(clip, cell);
      cached_cell = cell;
    }
    const auto i = static_cast<std::size_t>(f - begin);
    write_frame(clip, local, window, &out.local_rotation[i * static_cast<std::size_t>(joints) * 4],
                &out.root_translation[i * 3]);
  }
}

FrameLabel GeneratedSource::label(std::int64_t frame) const {
  DECLASH_ASSERT(frame >= 0 && frame < header_.num_frames);
  const int clip = clip_of(frame);
  const std::int64_t local = frame - header_.clips[clip].start;
  const Window w = window_of_cell(clip, local / clip_cell_[clip]);
  FrameLabel label;
  label.blend = blend_at(w, local);
  if (label.blend <= 0.0) return label;
  label.in_window = true;
  label.kind = w.kind;
  label.depth = w.depth;
  label.window_begin = header_.clips[clip].start + w.begin;
  label.window_length = w.length;
  return label;
}

}  // namespace declash::datasets
