#include "cli/model_options.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "engine/rigid_pairs.hpp"
#include "io/error.hpp"
#include "io/shapes_file.hpp"
#include "io/srdf.hpp"

namespace declash::cli {
namespace {

// "A B" (or "A:B"): two shape names or globs
engine::PairPattern parse_pair(const std::string& flag, const std::string& text) {
  const std::size_t split = text.find_first_of(" :");
  if (split == std::string::npos || split == 0 || split + 1 >= text.size())
    throw CLI::ValidationError(flag, "expected two shape names or globs, \"A B\" or \"A:B\" (got \"" + text + "\")");
  return {text.substr(0, split), text.substr(split + 1), flag.substr(2)};
}

std::string join_first(const std::vector<std::string>& names, std::size_t limit) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < limit; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > limit) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

// One frame at each of `at` into blocks: started in order (the source's serial part), finished on
// `threads` threads (0: all cores), since on a compressed file each sample inflates a chunk of its own
std::vector<engine::FrameBlock> read_samples(engine::FrameSource& source, const std::vector<std::int64_t>& at, int threads) {
  std::vector<engine::FrameBlock> blocks(at.size());
  for (std::size_t i = 0; i < at.size(); ++i) source.start_read(at[i], 1, blocks[i]);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, blocks.size(), [&](std::size_t i) { source.finish_read(blocks[i]); });
  });
  return blocks;
}

}  // namespace

void add_shape_options(CLI::App& cmd, ModelOptions& o, FlagChecks& checks) {
  const std::string group = "Collision shapes and pairs";
  cmd.add_option("--shapes", o.shapes,
                 "Collision shapes: seed (rho rule), body (anthropometric radii for human rigs) or a shapes FILE.json")
      ->group(group)
      ->capture_default_str();
  cmd.add_option("--shape-scale", o.shape_scale, "Every radius times this (below 1 lets natural skin contact pass)")
      ->group(group)
      ->capture_default_str();
  cmd.add_option("--pairs", o.pairs_file, "SRDF file: its <disable_collisions> pairs are not tested (declash pairs --srdf)")
      ->group(group);
  cmd.add_option("--exclude-pair", o.exclude_pairs, "\"A B\": never test shapes A and B (names or globs; repeatable)")
      ->group(group);
  cmd.add_option("--include-pair", o.include_pairs,
                 "\"A B\": test A and B even when a rule excluded them (not adjacent ones; repeatable)")
      ->group(group);
  cmd.add_flag("--keep-rest-overlaps", o.keep_rest_overlaps,
               "Test pairs that overlap in the rest pose and degenerate bones too (the seed's rule)")
      ->group(group);
  checks.within("--shape-scale", o.shape_scale, 0.01f, 100.0f);
}

ResolvedModel resolve_model(const ModelOptions& o, const engine::SkeletonSpec& file_skeleton, engine::Params& params,
                            bool new_defaults) {
  ResolvedModel out;
  engine::CollisionShapes shapes;
  if (o.shapes == "seed") shapes.source = engine::ShapeSource::seed;
  else if (o.shapes == "body") shapes.source = engine::ShapeSource::body;
  else shapes = io::read_shapes_file(o.shapes);
  shapes.scale = o.shape_scale;

  out.skeleton = file_skeleton;
  if (!shapes.is_seed()) {
    out.custom = true;
    out.shapes = engine::resolve_shapes(file_skeleton, shapes, params.rho);
    engine::apply_shapes(out.skeleton, out.shapes);
    if (!out.shapes.fallback_joints.empty())
      spdlog::warn("--shapes {}: {} of {} joints not placed by name, the rho rule sizes them: {}", o.shapes,
                   out.shapes.fallback_joints.size(), file_skeleton.joint_name.size(),
                   join_first(out.shapes.fallback_joints, 8));
    if (shapes.source == engine::ShapeSource::body || shapes.base == engine::ShapeSource::body)
      spdlog::info("--shapes body: stature {:.3f} m estimated from the rig's limbs", double(out.shapes.body_height));
  }
  out.provenance.emplace_back("shapes", shapes.source == engine::ShapeSource::file ? "file" : o.shapes);
  if (shapes.source == engine::ShapeSource::file) out.provenance.emplace_back("shapes_file", o.shapes);
  out.provenance.emplace_back("shape_scale", std::to_string(o.shape_scale));

  // pair rules: rest overlap and degenerate bones by default (not for the seed method), then explicit rules
  if (new_defaults && !o.keep_rest_overlaps) {
    params.exclude_rest_overlaps = true;
    out.rules.degenerate = true;
  }
  out.rules.rest_overlap = params.exclude_rest_overlaps;
  if (!o.pairs_file.empty())
    for (const io::SrdfPair& p : io::read_srdf(o.pairs_file))
      out.rules.exclude.push_back({p.link1, p.link2, "srdf: " + p.reason});
  for (const std::string& text : o.exclude_pairs) out.rules.exclude.push_back(parse_pair("--exclude-pair", text));
  for (const std::string& text : o.include_pairs) out.rules.include.push_back(parse_pair("--include-pair", text));
  std::string rules = std::string("adjacent") + (out.rules.degenerate ? ", degenerate" : "") +
                      (out.rules.rest_overlap ? ", rest overlap" : "");
  if (!o.pairs_file.empty()) rules += ", srdf " + o.pairs_file;
  if (!out.rules.exclude.empty()) rules += ", " + std::to_string(out.rules.exclude.size()) + " excluded";
  if (!out.rules.include.empty()) rules += ", " + std::to_string(out.rules.include.size()) + " included";
  out.provenance.emplace_back("pair_rules", rules);
  return out;
}

void add_rigid_pairs(engine::FrameSource& source, ResolvedModel& model, const engine::Params& params, int threads) {
  if (!model.rules.degenerate) return;  // the new defaults are off (--keep-rest-overlaps, --method seed)
  engine::Params all = params;
  all.exclude_rest_overlaps = false;
  const engine::Skeleton skel = engine::build_skeleton(model.skeleton, all, engine::PairRules{});
  constexpr double kTolerance = 1e-3;  // meters
  // a pair is measured until it has moved by more than the tolerance: the decisions below are the same
  engine::PairDistanceRange range(skel, kTolerance);
  const std::int64_t frames = source.header().num_frames;
  const std::int64_t samples = std::min<std::int64_t>(frames, 256);
  std::vector<std::int64_t> at;
  for (std::int64_t i = 0; i < samples; ++i) at.push_back(i * frames / samples);
  try {
    for (const engine::FrameBlock& block : read_samples(source, at, threads)) range.add_frame(block.local_rotation.data());
  } catch (const io::Error&) {
    return;  // a bad frame: the run itself reports it, naming the first one, as without this sample
  }
  const std::vector<engine::PairPattern> rigid = range.rigid_pairs(kTolerance);
  if (range.moving_pairs(kTolerance) * 2 < skel.num_pairs()) {
    spdlog::info("rigid pairs: most pairs keep their distance over the {} frames sampled (a static clip?): none excluded",
                 range.frames());
    return;
  }
  model.rules.rigid = rigid;
  if (!rigid.empty()) spdlog::info("rigid pairs: {} pairs keep their distance and overlap in every frame sampled: not tested", rigid.size());
}

}  // namespace declash::cli
