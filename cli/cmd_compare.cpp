// declash compare ORIGINAL.h5 REPAIRED.h5: how a repair changed a dataset (engine/motion_metrics.hpp):
// colliding frames left within 0.1 mm / 1 mm / at E = 0, joint rotation changes, jitter added.
// Energies are recomputed with the engine's detection on both files, with the given parameters.

#include <cinttypes>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/output_paths.hpp"
#include "cli/report.hpp"
#include "engine/batch_engine.hpp"
#include "engine/motion_metrics.hpp"
#include "engine/pipeline/clip_segments.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "io/error.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"

namespace declash::cli {
namespace {

struct CompareOptions {
  std::string original;
  std::string repaired;
  std::string json;
  engine::Params params;
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
};

// per-frame energies of every frame, each clip with its own skeleton
std::vector<engine::EnergyParts> frame_energies(const engine::MotionHeader& header, const engine::Params& params,
                                                const engine::Skeleton& base, const std::vector<engine::Skeleton>& clips,
                                                const std::vector<float>& rotations) {
  const auto n = static_cast<std::size_t>(header.num_frames);
  const std::size_t per_frame = static_cast<std::size_t>(header.num_joints()) * 4;
  engine::BatchEngine engine(params, header.num_joints(), 256);
  std::vector<engine::FrameStats> stats(n);
  std::vector<std::int64_t> hits(static_cast<std::size_t>(base.num_pairs()), 0);
  engine::ClipSegments segments(header);
  segments.for_each(0, header.num_frames, [&](std::int64_t first, std::int64_t count, int clip) {
    const auto begin = static_cast<std::size_t>(first);
    const auto frames = static_cast<std::size_t>(count);
    engine.check(clip < 0 ? base : clips[static_cast<std::size_t>(clip)],
                 std::span<const float>(rotations.data() + begin * per_frame, frames * per_frame),
                 std::span<engine::FrameStats>(stats.data() + begin, frames), hits);
  });
  std::vector<engine::EnergyParts> out(n);
  for (std::size_t f = 0; f < n; ++f) out[f] = stats[f].before;
  return out;
}

std::string percent(std::int64_t part, std::int64_t whole) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f %%", whole > 0 ? 100.0 * double(part) / double(whole) : 0.0);
  return text;
}

std::string format_table(const engine::MotionMetrics& m, const CompareOptions& o) {
  std::ostringstream out;
  char line[160];
  out << "compare " << o.original << " -> " << o.repaired << "\n";
  std::snprintf(line, sizeof line, "  frames %" PRId64 ", changed %" PRId64 ", colliding before %" PRId64
                ", after %" PRId64 "\n", m.frames, m.frames_changed, m.colliding_before, m.colliding_after);
  out << line;
  out << "  of the colliding frames: within 0.1 mm " << percent(m.within_0p1mm, m.colliding_before)
      << ", within 1 mm " << percent(m.within_1mm, m.colliding_before) << ", at E = 0 "
      << percent(m.zero_energy, m.colliding_before) << "\n";
  std::snprintf(line, sizeof line,
                "  largest joint rotation change: median %.5f rad, max %.5f rad (clean frames: max %.5f rad)\n",
                m.median_rotation_change, m.max_rotation_change, m.max_clean_rotation_change);
  out << line;
  std::snprintf(line, sizeof line,
                "  jitter (mean squared 2nd difference): %.6g -> %.6g m^2, added %+.3f %% (correction %.3f %%)\n",
                m.jitter_before, m.jitter_after, 100.0 * m.jitter_added, 100.0 * m.correction_jitter);
  out << line;
  return out.str();
}

std::string number(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

std::string format_json(const engine::MotionMetrics& m) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"frames\": " << m.frames << ",\n";
  o << "  \"frames_changed\": " << m.frames_changed << ",\n";
  o << "  \"colliding_frames_before\": " << m.colliding_before << ",\n";
  o << "  \"colliding_frames_after\": " << m.colliding_after << ",\n";
  o << "  \"colliding_within_0p1mm\": " << m.within_0p1mm << ",\n";
  o << "  \"colliding_within_1mm\": " << m.within_1mm << ",\n";
  o << "  \"colliding_at_zero_energy\": " << m.zero_energy << ",\n";
  o << "  \"median_rotation_change\": " << number(m.median_rotation_change) << ",\n";
  o << "  \"max_rotation_change\": " << number(m.max_rotation_change) << ",\n";
  o << "  \"max_clean_rotation_change\": " << number(m.max_clean_rotation_change) << ",\n";
  o << "  \"jitter_before\": " << number(m.jitter_before) << ",\n";
  o << "  \"jitter_after\": " << number(m.jitter_after) << ",\n";
  o << "  \"jitter_added\": " << number(m.jitter_added) << ",\n";
  o << "  \"correction_jitter\": " << number(m.correction_jitter) << "\n";
  o << "}\n";
  return o.str();
}

void read_all(io::Hdf5Reader& reader, engine::FrameBlock& block) {
  reader.read(0, reader.header().num_frames, block);
}

void run(const CompareOptions& o) {
  apply_verbosity(o.quiet, o.log_level);
  OutputPaths paths(o.force);
  paths.add_input(o.original, "the original file (the first argument)");
  paths.add_input(o.repaired, "the repaired file (the second argument)");
  paths.add_json_output(o.json);
  paths.check();
  io::preflight_hdf5_input(o.original);
  io::preflight_hdf5_input(o.repaired);
  io::Hdf5Reader original(o.original);
  io::Hdf5Reader repaired(o.repaired);
  const engine::MotionHeader& header = original.header();
  const engine::MotionHeader& other = repaired.header();
  // the two files must describe the same frames of the same body
  if (other.num_frames != header.num_frames || other.num_joints() != header.num_joints() ||
      other.clips.size() != header.clips.size() || other.skeleton.joint_parent != header.skeleton.joint_parent)
    throw io::Error(io::ErrorKind::bad_data, o.repaired + ": not the same frames, joints and clips as " + o.original);
  engine::FrameBlock before, after;
  read_all(original, before);
  read_all(repaired, after);

  const engine::Skeleton base = engine::build_skeleton(header.skeleton, o.params);
  const std::vector<engine::Skeleton> skeletons = engine::build_clip_skeletons(header, o.params);
  std::vector<engine::ClipRange> clips;
  for (std::size_t k = 0; k < header.clips.size(); ++k)
    clips.push_back({&skeletons[k], header.clips[k].start, header.clips[k].length});
  const std::vector<engine::EnergyParts> e_before = frame_energies(header, o.params, base, skeletons, before.local_rotation);
  const std::vector<engine::EnergyParts> e_after = frame_energies(header, o.params, base, skeletons, after.local_rotation);
  const engine::MotionMetrics m = engine::compare_motion(clips, header.num_joints(), before.local_rotation,
                                                         after.local_rotation, before.root_translation, e_before, e_after);
  if (!o.json.empty()) write_json_output(o.json, format_json(m));
  // with `--json -` standard output carries the JSON alone, so the table goes to stderr
  if (!o.quiet) std::fputs(format_table(m, o).c_str(), is_standard_output(o.json) ? stderr : stdout);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare a repaired dataset with its original: separation, rotation change, jitter");
  cmd->add_option("original", options->original, "The dataset before repair")->required();
  cmd->add_option("repaired", options->repaired, "The same dataset after repair")->required();
  cmd->add_option("--json", options->json, "Also write the metrics as JSON here (-: to standard output)");
  add_force_flag(*cmd, options->force);
  cmd->add_option("--rho", options->params.rho, "Sphere radius per meter of bone length")->capture_default_str();
  cmd->add_option("--lambda", options->params.lambda, "Weight of the capsule energy")->capture_default_str();
  cmd->add_option("--exclude-depth", options->params.exclude_depth, "Joint pairs this close in the tree are not tested")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_flag("--exclude-rest-overlaps", options->params.exclude_rest_overlaps,
                "Also skip pairs that already overlap in the rest pose (as repair --exclude-rest-overlaps)");
  add_verbosity_options(*cmd, options->quiet, options->log_level);
  cmd->callback([options] { run(*options); });
}

}  // namespace declash::cli
