#include "report/gather.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <span>
#include <stdexcept>

#include "engine/motion_metrics.hpp"
#include "engine/params.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/pipeline/slide_charts.hpp"
#include "engine/scalar_reference.hpp"
#include "engine/segment_distance.hpp"
#include "io/error.hpp"
#include "io/hdf5_reader.hpp"
#include "io/provenance.hpp"
#include "io/shortest_decimal.hpp"
#include "io/stats_reader.hpp"
#include "report/envelope.hpp"
#include "report/frame_pass.hpp"
#include "report/text_format.hpp"

namespace declash::report {
namespace {

using Vec3 = engine::scalar::Vec3<float>;
using Quat = engine::scalar::Quat<float>;

std::size_t at(std::int64_t i) { return static_cast<std::size_t>(i); }

// the JSON summary's headline numbers (cli/report.cpp, format_json_summary), from /stats
void add_headline(ReportModel& m, const io::StoredStats& s, const io::Provenance& provenance, const FramePass& pass) {
  auto add = [&](const char* key, const char* label, const std::string& text, const std::string& value) {
    m.headline.push_back({key, label, text, value});
  };
  auto count = [&](const char* key, const char* label, std::int64_t n, std::int64_t whole) {
    add(key, label, whole > 0 ? with_commas(n) + " (" + percent_text(n, whole) + ")" : with_commas(n), std::to_string(n));
  };
  std::array<std::int64_t, engine::kFrameStatusCount> status{};
  std::int64_t before = 0, after = 0, frames = 0;
  double energy_before = 0.0, energy_after = 0.0;
  float deepest_before = 0.0f, deepest_after = 0.0f;
  for (std::size_t k = 0; k < s.clips.frames.size(); ++k) {
    frames += s.clips.frames[k];
    before += s.clips.colliding_before[k];
    after += s.clips.colliding_after[k];
    for (std::size_t st = 0; st < status.size(); ++st) status[st] += s.clips.status_count[st][k];
    energy_before += s.clips.energy_before[k];
    energy_after += s.clips.energy_after[k];
    deepest_before = std::max(deepest_before, s.clips.max_penetration_before[k]);
    deepest_after = std::max(deepest_after, s.clips.max_penetration_after[k]);
  }
  const std::int64_t within_0p1 = pass.within_0p1, within_1 = pass.within_1, zero = pass.zero;
  m.frames = frames;
  m.colliding_before = before;
  const bool r = m.repaired;
  add("command", "command", m.command.empty() ? "(not recorded)" : m.command, m.command);
  if (const io::ProvenanceAttribute* a = provenance.find("input_file")) add("input", "input", a->text, a->text);
  if (r)
    if (const io::ProvenanceAttribute* a = provenance.find("method")) add("method", "method", a->text, a->text);
  count("frames", "frames checked", frames, 0);
  count("clips", "clips", static_cast<std::int64_t>(s.clips.frames.size()), 0);
  count("colliding_frames_before", "colliding before", before, frames);
  if (r) count("colliding_frames_after", "colliding after (E > 0)", after, frames);
  count("clean_frames", "clean", status[0], frames);
  if (r) {
    count("repaired_frames", "repaired", status[1], frames);
    count("reduced_frames", "reduced", status[2], frames);
    count("unchanged_frames", "unchanged", status[3], frames);
  }
  count("invalid_frames", "invalid (left untouched)", status[4], frames);
  if (r) {
    count("smoothed_frames", "smoothed", status[5], frames);
    count("colliding_within_0p1mm", "of the colliding: within 0.1 mm", within_0p1, before);
    count("colliding_within_1mm", "of the colliding: within 1 mm", within_1, before);
    count("colliding_at_zero_energy", "of the colliding: at E = 0", zero, before);
  }
  add("energy_before", "energy before", general(energy_before) + " m²", io::shortest_decimal_text(energy_before));
  if (r) add("energy_after", "energy after", general(energy_after) + " m²", io::shortest_decimal_text(energy_after));
  add("max_penetration_before", "deepest penetration before", length_text(deepest_before),
      io::shortest_decimal_text(deepest_before));
  if (r)
    add("max_penetration_after", "deepest penetration after", length_text(deepest_after),
        io::shortest_decimal_text(deepest_after));
  const std::int64_t pair_frames = s.pairs.broadphase_tested + s.pairs.broadphase_culled;
  count("broadphase_culled_pair_frames", "capsule pair-frames culled by the broadphase", s.pairs.broadphase_culled,
        pair_frames);
  if (const io::ProvenanceAttribute* a = provenance.find("input_checksum")) add("input_checksum", "input checksum", a->text, a->text);
}

// the drawing planes: up is the axis the bones run along most (legs and spine outweigh outstretched arms
// in a T-pose), pointing away from the longer (leg) side unless the body lies almost entirely on one side
// of the root; front is the wider of the two others
void choose_axes(ReportModel& m) {
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, along[3] = {0, 0, 0};
  const std::size_t joints = m.joint_name.size();
  const std::vector<float>& x = m.rest_position;
  for (std::size_t j = 0; j < joints; ++j)
    for (std::size_t c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], x[3 * j + c]);
      hi[c] = std::max(hi[c], x[3 * j + c]);
      if (m.joint_parent[j] >= 0) along[c] += std::fabs(x[3 * j + c] - x[3 * at(m.joint_parent[j]) + c]);
    }
  int up = 0;
  for (int c = 1; c < 3; ++c)
    if (along[c] > along[up]) up = c;
  const float below = -lo[up], above = hi[up];
  if (below < 0.1f * above) m.up_sign = 1.0f;
  else if (above < 0.1f * below) m.up_sign = -1.0f;
  else m.up_sign = above <= below ? 1.0f : -1.0f;
  const int a = (up + 1) % 3, b = (up + 2) % 3;
  m.up_axis = up;
  m.front_axis = hi[a] - lo[a] >= hi[b] - lo[b] ? a : b;
  m.side_axis = m.front_axis == a ? b : a;
}

// world positions relative to the root with the root's rotation removed; penetrating pairs and the deepest
Pose pose_of(const engine::Skeleton& skel, const engine::Params& params, const float* wxyz) {
  const auto joints = static_cast<std::size_t>(skel.num_joints);
  std::vector<Quat> local(joints), world(joints);
  std::vector<Vec3> x(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    local[j] = Quat(wxyz[4 * j], wxyz[4 * j + 1], wxyz[4 * j + 2], wxyz[4 * j + 3]);
    // FK uses R(q / |q|): normalise, and draw an unreadable quaternion as no rotation
    const float norm = local[j].norm();
    local[j] = std::isfinite(norm) && norm > 0.0f ? Quat(local[j].coeffs() / norm) : Quat::Identity();
  }
  local[0] = Quat::Identity();
  engine::scalar::forward_kinematics<float>(skel, local.data(), Vec3::Zero(), x.data(), world.data());
  Pose pose;
  pose.present = true;
  pose.position.resize(joints * 3);
  for (std::size_t j = 0; j < joints; ++j)
    for (int c = 0; c < 3; ++c) pose.position[3 * j + static_cast<std::size_t>(c)] = x[j][c];
  std::vector<std::uint8_t> hit;
  (void)engine::scalar::energy<float>(skel, params, x.data(), &hit);
  const std::size_t spheres = skel.sphere_pairs.size();
  for (std::size_t k = 0; k < hit.size(); ++k) {
    if (!hit[k]) continue;
    pose.penetrating_pairs.push_back(static_cast<int>(k));
    float depth = 0.0f;
    if (k < spheres) {
      const engine::JointPair p = skel.sphere_pairs[k];
      depth = skel.joint_radius[at(p.i)] + skel.joint_radius[at(p.j)] - (x[at(p.i)] - x[at(p.j)]).norm();
    } else {
      const engine::BonePair p = skel.capsule_pairs[k - spheres];
      const auto c = engine::closest_segment_segment<float>(x[at(skel.joint_parent[at(p.m)])], x[at(p.m)],
                                                            x[at(skel.joint_parent[at(p.n)])], x[at(p.n)]);
      depth = skel.capsule_radius(p.m) + skel.capsule_radius(p.n) - c.distance;
    }
    if (pose.deepest_pair < 0 || depth > pose.deepest) {
      pose.deepest_pair = static_cast<int>(k);
      pose.deepest = depth;
    }
  }
  return pose;
}

// reads single frames and short stretches through the direct reader where the file allows it: on a
// deflated file each sampled frame costs its chunk's inflate, faster in libdeflate than in libhdf5's zlib
// (report --original on a 1 M-frame gzip file: 0.75 -> 0.47 s of CPU, perf/RESULTS.md)
class FrameReader {
 public:
  explicit FrameReader(const std::string& path)
      : owned_(std::make_unique<io::Hdf5Reader>(path, true)), reader_(owned_.get()), slides_(reader_->header().skeleton) {}
  // a reader the caller keeps open (the run's own input reader)
  explicit FrameReader(io::Hdf5Reader& reader) : reader_(&reader), slides_(reader.header().skeleton) {}
  const engine::MotionHeader& header() const { return reader_->header(); }
  // the engine's rotations of a frame (wxyz): a robot's slides on their charts, so FK moves them
  const float* rotations(std::int64_t frame) {
    if (const auto hit = fetched_.find(frame); hit != fetched_.end()) return hit->second.data();
    read(frame, 1);
    return block_.local_rotation.data();
  }
  // reads these frames at once for rotations() to serve (instead of the ones fetched before): each
  // inflates its own chunk of a deflated file, so they are finished on the workers (started in frame
  // order, as the pipeline's source wants them)
  void prefetch(std::vector<std::int64_t> frames) {
    fetched_.clear();
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    std::vector<engine::FrameBlock> blocks(frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) reader_->start_read(frames[i], 1, blocks[i]);
    tbb::parallel_for(std::size_t{0}, blocks.size(), [&](std::size_t i) { reader_->finish_read(blocks[i]); });
    for (std::size_t i = 0; i < frames.size(); ++i) {
      slides_.put_on(blocks[i], kept_);
      fetched_[frames[i]] = std::move(blocks[i].local_rotation);
    }
  }
  // frames [begin, begin + count), wxyz as rotations() gives them, and their root translations
  void range(std::int64_t begin, std::int64_t count, std::vector<float>& rotations, std::vector<float>& root) {
    read(begin, count);
    rotations = block_.local_rotation;
    root = block_.root_translation;
  }

 private:
  void read(std::int64_t begin, std::int64_t count) {
    reader_->read(begin, count, block_);
    slides_.put_on(block_, kept_);
  }
  std::unique_ptr<io::Hdf5Reader> owned_;
  io::Hdf5Reader* reader_;
  engine::SlideCharts slides_;
  std::vector<float> kept_;
  engine::FrameBlock block_;
  std::map<std::int64_t, std::vector<float>> fetched_;  // by prefetch()
};

int clip_of(const engine::MotionHeader& h, std::int64_t frame) {
  for (std::size_t k = 0; k < h.clips.size(); ++k)
    if (frame >= h.clips[k].start && frame < h.clips[k].start + h.clips[k].length) return static_cast<int>(k);
  return -1;
}

const engine::Skeleton& skeleton_for(int clip, const engine::Skeleton& base, const std::vector<engine::Skeleton>& clips) {
  return clip < 0 ? base : clips[static_cast<std::size_t>(clip)];
}

void check_same_motion(const engine::MotionHeader& file, const engine::MotionHeader& original, const std::string& file_path,
                       const std::string& original_path) {
  if (file.num_frames != original.num_frames || file.num_joints() != original.num_joints() ||
      file.clips.size() != original.clips.size() || file.skeleton.joint_parent != original.skeleton.joint_parent)
    throw io::Error(io::ErrorKind::bad_data,
                    original_path + ": not the same frames, joints and clips as " + file_path + " (" +
                        std::to_string(original.num_frames) + " frames, " + std::to_string(original.num_joints()) +
                        " joints, " + std::to_string(original.clips.size()) + " clips against " +
                        std::to_string(file.num_frames) + ", " + std::to_string(file.num_joints()) + ", " +
                        std::to_string(file.clips.size()) + ")");
}

// deepest frames, deepest first, as indices into c: one per colliding stretch (a run of colliding
// frames) first, then at most one per 30 frames, then any, so that one long collision does not fill the page
std::vector<std::size_t> pick_deepest(const CollidingFrames& c, int wanted) {
  const std::vector<std::int64_t>& colliding = c.frame;
  std::vector<std::int64_t> run;  // which stretch each colliding frame belongs to
  run.reserve(colliding.size());
  for (std::size_t i = 0; i < colliding.size(); ++i) {
    const bool joins = i > 0 && colliding[i - 1] == colliding[i] - 1;
    run.push_back(joins ? run.back() : static_cast<std::int64_t>(run.size()));
  }
  auto deeper = [&](std::size_t a, std::size_t b) {
    const float pa = c.before[a], pb = c.before[b];
    return pa != pb ? pa > pb : a < b;
  };
  // the first pass picks the first frame of each stretch in depth order, which is the stretch's own
  // deepest: with enough stretches that is all, and only the stretches' deepest frames need sorting
  // (not every colliding frame: a million of them in a 10 M-frame file)
  std::vector<std::size_t> best;  // per stretch, its deepest colliding frame (index into colliding)
  for (std::size_t i = 0; i < colliding.size(); ++i)
    if (i == 0 || run[i] != run[i - 1]) best.push_back(i);
    else if (deeper(i, best.back())) best.back() = i;
  if (wanted >= 0 && best.size() >= static_cast<std::size_t>(wanted)) {
    std::partial_sort(best.begin(), best.begin() + wanted, best.end(), deeper);
    best.resize(static_cast<std::size_t>(wanted));
    return best;
  }
  std::vector<std::size_t> order(colliding.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), deeper);
  std::vector<std::size_t> picked;
  for (const std::int64_t spacing : {std::int64_t{-1}, std::int64_t{30}, std::int64_t{1}}) {
    for (std::size_t i = 0; i < order.size() && static_cast<int>(picked.size()) < wanted; ++i) {
      const std::size_t k = order[i];
      const bool near = std::any_of(picked.begin(), picked.end(), [&](std::size_t q) {
        return spacing < 0 ? run[q] == run[k] : std::llabs(colliding[q] - colliding[k]) < spacing;
      });
      if (!near) picked.push_back(k);
    }
    if (static_cast<int>(picked.size()) >= wanted) break;
  }
  std::sort(picked.begin(), picked.end(), deeper);
  return picked;
}

Histogram histogram(const std::vector<std::vector<double>>& series, const std::vector<std::string>& names, double lo,
                    double hi, int bins) {
  Histogram h;
  h.lo = lo;
  h.width = (hi - lo) / bins;
  h.series = names;
  for (const std::vector<double>& values : series) {
    std::vector<std::int64_t> counts(static_cast<std::size_t>(bins), 0);
    for (const double v : values) {
      const int b = std::clamp(static_cast<int>(std::floor((v - lo) / h.width)), 0, bins - 1);
      ++counts[static_cast<std::size_t>(b)];
      ++h.samples;
    }
    h.counts.push_back(std::move(counts));
  }
  return h;
}

// a round upper bound for an axis: 1, 2 or 5 times a power of ten, at least value
double nice_ceiling(double value) {
  if (!(value > 0.0)) return 1.0;
  const double power = std::pow(10.0, std::floor(std::log10(value)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= value) return m * power;
  return 10.0 * power;
}

}  // namespace

ReportModel gather_report(const GatherOptions& o) {
  ReportModel m;
  m.file = o.file;
  m.original = o.original;
  const io::StoredStats s = io::read_stored_stats(o.file, io::FrameColumns::shape_only);
  const io::Provenance provenance = io::read_provenance(o.file);
  if (o.frame_pass != nullptr && o.frame_pass->buckets != o.timeline_buckets)
    throw std::logic_error("gather_report: the frame pass was built for another timeline length");
  const FramePass pass = o.frame_pass != nullptr ? std::move(*o.frame_pass) : stream_frame_pass(o.file, s.header, o.timeline_buckets);
  engine::Params params;
  (void)io::apply_provenance_params(provenance, params);
  m.command = provenance.command();
  m.repaired = provenance.is_repair() || m.command == "repair";
  for (const io::ProvenanceAttribute& a : provenance.attributes) m.provenance.emplace_back(a.name, a.text);
  add_headline(m, s, provenance, pass);

  const engine::MotionHeader& header = s.header;
  engine::Skeleton base = engine::build_skeleton(header.skeleton, params);
  std::vector<engine::Skeleton> clip_skeletons = engine::build_clip_skeletons(header, params);
  // the pairs the run tested (its rules depend on its data and flags, which /provenance does not hold in full)
  io::use_stored_pairs(base, s.pairs, o.file);
  for (engine::Skeleton& clip : clip_skeletons) io::use_stored_pairs(clip, s.pairs, o.file);

  // the skeleton at rest (identity rotations), root at the origin
  const auto joints = static_cast<std::size_t>(header.num_joints());
  m.joint_name = base.joint_name;
  m.joint_parent = base.joint_parent;
  m.joint_radius = base.joint_radius;
  {
    std::vector<float> identity(joints * 4, 0.0f);
    for (std::size_t j = 0; j < joints; ++j) identity[4 * j] = 1.0f;
    m.rest_position = pose_of(base, params, identity.data()).position;
  }
  choose_axes(m);

  // pairs, and how often each joint (its sphere) or its bone (capsule of joint m) takes part
  m.joint_involvement.assign(joints, 0);
  for (std::size_t p = 0; p < s.pairs.name.size(); ++p) {
    m.pairs.push_back({s.pairs.name[p], s.pairs.capsule[p] != 0, s.pairs.a[p], s.pairs.b[p], s.pairs.frames_before[p],
                       s.pairs.frames_after[p]});
    m.joint_involvement[at(s.pairs.a[p])] += s.pairs.frames_before[p];
    m.joint_involvement[at(s.pairs.b[p])] += s.pairs.frames_before[p];
  }

  // where before and after poses come from: the original, and the file itself when it holds frames
  std::unique_ptr<FrameReader> before_frames, after_frames;
  if (!o.original.empty()) {
    before_frames = o.original_reader != nullptr ? std::make_unique<FrameReader>(*o.original_reader)
                                                  : std::make_unique<FrameReader>(o.original);
    check_same_motion(header, before_frames->header(), o.file, o.original);
  }
  if (s.has_frames) {
    auto self = std::make_unique<FrameReader>(o.file);
    if (m.repaired) after_frames = std::move(self);
    else if (!before_frames) before_frames = std::move(self);  // a check output that kept frames: they are the input
  }
  if (!before_frames)
    m.notes.push_back("poses before repair and each clip's worst pair need the original frames: give --original IN.h5");
  if (m.repaired && !after_frames) m.notes.push_back(o.file + " holds no frames: poses after repair are not shown");

  // clips: table rows and timelines
  constexpr std::size_t kPrefetchClips = 1024;  // clips whose deepest frames are read at once (memory stays small)
  for (std::size_t k = 0; k < header.clips.size(); ++k) {
    if (before_frames && k % kPrefetchClips == 0) {
      std::vector<std::int64_t> wanted;  // each clip's deepest frame, for its worst pair
      for (std::size_t j = k; j < std::min(header.clips.size(), k + kPrefetchClips); ++j)
        if (header.clips[j].length > 0 && s.clips.colliding_before[j] > 0) wanted.push_back(header.clips[j].start + pass.deepest[j]);
      before_frames->prefetch(std::move(wanted));
    }
    const engine::ClipInfo& c = header.clips[k];
    ClipRow row;
    row.name = c.name;
    row.start = c.start;
    row.frames = c.length;
    row.fps = c.fps;
    row.colliding_before = s.clips.colliding_before[k];
    row.colliding_after = s.clips.colliding_after[k];
    for (std::size_t st = 0; st < row.status_count.size(); ++st) row.status_count[st] = s.clips.status_count[st][k];
    row.max_penetration_before = s.clips.max_penetration_before[k];
    row.max_penetration_after = s.clips.max_penetration_after[k];
    static const char* kMasks[] = {"clean", "repaired", "unresolved"};
    for (std::size_t mask = 0; mask < 3; ++mask)
      if (std::find(s.masks[mask].begin(), s.masks[mask].end(), c.name) != s.masks[mask].end()) row.mask = kMasks[mask];
    if (c.length > 0) {
      row.before = pass.before[k].envelope();
      if (m.repaired) row.after = pass.after[k].envelope();
      row.status_mask = pass.status[k].masks();
    }
    // the worst pair: the deepest pair of the clip's deepest frame
    if (before_frames && row.colliding_before > 0) {
      const Pose pose = pose_of(clip_skeletons[k], params, before_frames->rotations(c.start + pass.deepest[k]));
      if (pose.deepest_pair >= 0) row.worst_pair = s.pairs.name[at(pose.deepest_pair)];
    }
    m.clips.push_back(std::move(row));
  }

  // the deepest frames, before and after, read at once
  const std::vector<std::size_t> deepest = pick_deepest(pass.colliding, o.deepest_frames);
  std::vector<std::int64_t> deepest_frames;
  for (const std::size_t i : deepest) deepest_frames.push_back(pass.colliding.frame[i]);
  if (before_frames) before_frames->prefetch(deepest_frames);
  if (after_frames) after_frames->prefetch(deepest_frames);
  for (const std::size_t i : deepest) {
    const std::int64_t f = pass.colliding.frame[i];
    DeepFrame d;
    d.frame = f;
    d.clip = clip_of(header, f);
    d.frame_in_clip = d.clip < 0 ? f : f - header.clips[at(d.clip)].start;
    d.penetration_before = pass.colliding.before[i];
    d.penetration_after = pass.colliding.after[i];
    d.status = pass.colliding.status[i];
    const engine::Skeleton& skel = skeleton_for(d.clip, base, clip_skeletons);
    if (before_frames) d.before = pose_of(skel, params, before_frames->rotations(f));
    if (after_frames) d.after = pose_of(skel, params, after_frames->rotations(f));
    m.deepest.push_back(std::move(d));
  }

  // joint rotation change of the frames the run moved (degrees), repaired and smoothed apart
  if (m.repaired)
    m.rotation_change = histogram(pass.rotation_change, {"repaired", "smoothed", "reduced or unchanged"}, 0.0,
                                  nice_ceiling(pass.largest_rotation_change), 40);

  // jitter added over changed stretches (runs of moved frames in one clip, 2 frames of context each side),
  // with compare's metric (engine::compare_motion), on an even sample of the stretches
  if (m.repaired && before_frames && after_frames) {
    std::vector<Stretch> stretches;  // by clip, then frame
    for (const std::vector<Stretch>& of_clip : pass.stretches) stretches.insert(stretches.end(), of_clip.begin(), of_clip.end());
    m.jitter_stretches_total = static_cast<std::int64_t>(stretches.size());
    const std::size_t samples = std::min<std::size_t>(stretches.size(), static_cast<std::size_t>(std::max(o.jitter_samples, 0)));
    std::vector<double> added;
    std::vector<float> rot_before, rot_after, root, root_after;
    for (std::size_t i = 0; i < samples; ++i) {
      const Stretch& st = stretches[i * stretches.size() / samples];
      const std::int64_t n = st.end - st.begin;
      if (n < 3) continue;
      before_frames->range(st.begin, n, rot_before, root);
      after_frames->range(st.begin, n, rot_after, root_after);
      const engine::ClipRange range{&clip_skeletons[at(st.clip)], 0, n};
      const std::vector<engine::EnergyParts> none(at(n));
      const engine::MotionMetrics metrics = engine::compare_motion(std::span<const engine::ClipRange>(&range, 1),
                                                                   header.num_joints(), rot_before, rot_after, root, none, none);
      if (metrics.jitter_before > 0.0) added.push_back(100.0 * metrics.jitter_added);
    }
    double lo = 0.0, hi = 0.0;
    for (const double a : added) {
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    const double bound = nice_ceiling(std::max(std::fabs(lo), std::fabs(hi)));
    m.jitter_added = histogram({added}, {"changed stretches"}, lo < 0.0 ? -bound : 0.0, bound, 40);
  } else if (m.repaired) {
    m.notes.push_back("the jitter a repair added needs both the original and the repaired frames: give --original IN.h5");
  }
  return m;
}

}  // namespace declash::report
