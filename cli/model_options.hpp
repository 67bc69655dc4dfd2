#pragma once
// The collision model beyond engine::Params, shared by check and repair: --shapes, --shape-scale
// (engine/collision_shapes.hpp) and the pair rules --pairs, --exclude-pair, --include-pair,
// --keep-rest-overlaps (engine/pair_rules.hpp), resolved against a file's skeleton.

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cli/flag_checks.hpp"
#include "engine/collision_shapes.hpp"
#include "engine/pair_rules.hpp"
#include "engine/params.hpp"
#include "engine/pipeline/frame_io.hpp"
#include "engine/skeleton.hpp"

namespace declash::cli {

struct ModelOptions {
  std::string shapes = "seed";               // seed | body | FILE.json
  float shape_scale = 1.0f;
  std::string pairs_file;                    // SRDF whose <disable_collisions> are excluded
  std::vector<std::string> exclude_pairs;    // "A B": glob patterns of the two shapes
  std::vector<std::string> include_pairs;
  bool keep_rest_overlaps = false;           // turn the rest-overlap and degenerate defaults off
};

// Adds --shapes, --shape-scale, --pairs, --exclude-pair, --include-pair, --keep-rest-overlaps.
void add_shape_options(CLI::App& cmd, ModelOptions& options, FlagChecks& checks);

// What a run uses: the skeleton with the shapes' radii (custom false: the file's own, untouched), the
// pair rules, and what to record in /provenance.
struct ResolvedModel {
  bool custom = false;
  engine::SkeletonSpec skeleton;
  engine::ResolvedShapes shapes;
  engine::PairRules rules;
  std::vector<std::pair<std::string, std::string>> provenance;
};

// Resolves options for the file's skeleton (warning about joints --shapes body could not place).
// new_defaults: the rest-overlap and degenerate rules are on (every method but seed); params'
// exclude_rest_overlaps is set accordingly so that /provenance and compare see it.
ResolvedModel resolve_model(const ModelOptions& options, const engine::SkeletonSpec& file_skeleton,
                            engine::Params& params, bool new_defaults);

// Rigid attachments from the data: samples up to 256 frames spread over the source; a pair whose
// distance stays within 1 mm and whose shapes overlap in all of them goes to model.rules.rigid. A sample
// in which most pairs do not move (a static clip) decides nothing. Only with the new defaults. The
// samples are read on `threads` threads (0: all cores).
void add_rigid_pairs(engine::FrameSource& source, ResolvedModel& model, const engine::Params& params, int threads);

}  // namespace declash::cli
