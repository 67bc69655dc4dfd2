#pragma once
// The deterministic synthetic corpus: K clips of walking / dancing motion on a built-in skeleton, with
// a chosen fraction of frames pushed into self-collision. Every frame is a closed-form function of
// (seed, frame index), so any range can be produced on demand, in any order and split, with memory that
// does not grow with the corpus (a 4-million-frame file streams through a few kilobytes of state).
//
// Collisions: each clip is cut into cells of a few seconds; in each cell one window of frames (seeded
// position, about colliding_fraction of the cell) blends the limbs of one collision kind (legs crossing,
// forearm through the trunk, forearms crossing, hand into the face, hand into the thigh) towards a target
// pose whose deepest penetration is a seeded depth, log-uniform in [min_depth, max_depth] (3 mm to 6 cm by
// default, capped by what the kind reaches), with a smooth ramp at both ends (ramp frames are shallower). Frames outside windows are the plain motion, which is collision free under default Params.

#include <cstdint>
#include <vector>

#include "datasets/motion_model.hpp"
#include "engine/params.hpp"
#include "engine/pipeline/frame_io.hpp"
#include "engine/skeleton.hpp"

namespace declash::datasets {

struct GeneratorOptions {
  SkeletonKind skeleton = SkeletonKind::smpl24;
  std::int64_t frames = 0;          // N >= clips
  int clips = 1;                    // K >= 1
  std::uint64_t seed = 0;
  double colliding_fraction = 0.0;  // in [0, 1]; about this share of frames collide (saturates near 0.95)
  float fps = 30.0f;                // > 0, the same for every clip
  // meters: each window's full-blend depth is log-uniform in [min_depth, max_depth], capped at 0.9 of
  // what its kind reaches; kinds that cannot reach min_depth are not used
  double min_depth = 0.003;         // in [kLowestDepth, max_depth]
  double max_depth = 0.06;          // in [min_depth, kMaxDepth]
};

// Where one frame stands with respect to the collision windows.
struct FrameLabel {
  bool in_window = false;      // false: the plain motion, collision free
  CollisionKind kind = CollisionKind::legs_cross_left;
  double depth = 0.0;          // meters, deepest penetration of the kind's target pose
  double blend = 0.0;          // in (0, 1] inside a window: how far the limbs are towards the target
  std::int64_t window_begin = 0;   // global frame range of the window
  std::int64_t window_length = 0;
};

class GeneratedSource final : public engine::FrameSource {
 public:
  // Throws std::invalid_argument when an option is out of range.
  explicit GeneratedSource(const GeneratorOptions& options);

  const engine::MotionHeader& header() const override { return header_; }
  std::int64_t chunk_frames() const override { return kChunkFrames; }
  // Frames [begin, begin + count) in wxyz order; requires 0 <= begin <= begin + count <= N (asserted).
  void read(std::int64_t begin, std::int64_t count, engine::FrameBlock& out) override;

  // The collision window a frame falls in, if any (0 <= frame < N).
  FrameLabel label(std::int64_t frame) const;
  // Deepest penetration (meters) a kind's target family reaches on this skeleton; 0 when unused.
  double max_depth(CollisionKind kind) const { return kind_max_depth_[static_cast<int>(kind)]; }
  const GeneratorOptions& options() const { return options_; }

  static constexpr std::int64_t kChunkFrames = 1024;
  static constexpr double kMinDepth = 0.003;   // meters: the default min_depth, and the depth a kind
                                               // must reach twice over to be used
  static constexpr double kMaxDepth = 0.06;    // meters: the default and largest max_depth
  static constexpr double kLowestDepth = 1e-5; // meters: the smallest min_depth (float32 poses resolve it)
  static constexpr int kCalibrationSteps = 128;

 private:
  struct Window {
    std::int64_t begin = 0;   // clip-local first frame
    std::int64_t length = 0;  // 0: the cell has no window
    CollisionKind kind = CollisionKind::legs_cross_left;
    double depth = 0.0;
    double intensity = 0.0;   // u of collision_target giving that depth
  };

  int clip_of(std::int64_t frame) const;
  Window window_of_cell(int clip, std::int64_t cell) const;
  double blend_at(const Window& w, std::int64_t local) const;
  void calibrate();
  double intensity_for_depth(CollisionKind kind, double depth) const;
  void write_frame(int clip, std::int64_t local, const Window& window, float* rotation, float* root) const;

  GeneratorOptions options_;
  engine::MotionHeader header_;
  engine::Skeleton skeleton_;
  Rig rig_;
  std::vector<ClipMotion> clip_motion_;     // [K]
  std::vector<std::int64_t> clip_cell_;     // [K] cell length in frames
  std::int64_t ramp_frames_ = 0;
  // [kind][kCalibrationSteps + 1] deepest penetration of collision_target(kind, i / steps)
  std::vector<std::vector<double>> kind_depth_;
  std::vector<double> kind_max_depth_;      // [kind]
  std::vector<CollisionKind> kinds_;        // kinds that reach kMinDepth on this skeleton
};

}  // namespace declash::datasets
