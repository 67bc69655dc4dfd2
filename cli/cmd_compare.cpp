// declash compare ORIGINAL.h5 REPAIRED.h5: how a repair changed a dataset (engine/motion_metrics.hpp):
// colliding frames left within 0.1 mm / 1 mm / at E = 0, joint rotation changes, jitter added.
// Energies are recomputed with the engine's detection on both files, with the collision model the repair
// recorded in its /provenance (flags given on the command line override it, with a warning). The input
// checksum the repair recorded must be the original's: two files that are not original and repair of
// each other are refused, and two given in swapped order are compared the right way round, with a warning.

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include <spdlog/spdlog.h>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/number_text.hpp"
#include "cli/output_paths.hpp"
#include "cli/report.hpp"
#include "engine/batch_engine.hpp"
#include "engine/motion_metrics.hpp"
#include "engine/pipeline/clip_segments.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/pipeline/slide_charts.hpp"
#include "io/error.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/provenance.hpp"
#include "io/stats_reader.hpp"

namespace declash::cli {
namespace {

struct CompareOptions {
  std::string original;
  std::string repaired;
  std::string json;
  engine::Params params;   // as parsed: defaults where a flag was not given
  FlagChecks checks;
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
  const CLI::App* command = nullptr;  // to tell which flags were given
};

// the model flags compare takes: the Params field each sets, how to copy it and how it reads
struct ModelFlag {
  const char* flag;
  const char* field;
  void (*copy)(const engine::Params& from, engine::Params& to);
  std::string (*text)(const engine::Params& p);
};
std::string yes_no(bool value) { return value ? "on" : "off"; }
const ModelFlag kModelFlags[] = {
    {"--rho", "rho", [](const engine::Params& f, engine::Params& t) { t.rho = f.rho; },
     [](const engine::Params& p) { return shortest_decimal(p.rho); }},
    {"--lambda", "lambda", [](const engine::Params& f, engine::Params& t) { t.lambda = f.lambda; },
     [](const engine::Params& p) { return shortest_decimal(p.lambda); }},
    {"--exclude-depth", "exclude_depth", [](const engine::Params& f, engine::Params& t) { t.exclude_depth = f.exclude_depth; },
     [](const engine::Params& p) { return std::to_string(p.exclude_depth); }},
    {"--exclude-rest-overlaps", "exclude_rest_overlaps",
     [](const engine::Params& f, engine::Params& t) { t.exclude_rest_overlaps = f.exclude_rest_overlaps; },
     [](const engine::Params& p) { return yes_no(p.exclude_rest_overlaps); }},
    {"--quat-tolerance", "quat_norm_tolerance",
     [](const engine::Params& f, engine::Params& t) { t.quat_norm_tolerance = f.quat_norm_tolerance; },
     [](const engine::Params& p) { return shortest_decimal(p.quat_norm_tolerance); }},
    {"--renormalize", "renormalize", [](const engine::Params& f, engine::Params& t) { t.renormalize = f.renormalize; },
     [](const engine::Params& p) { return yes_no(p.renormalize); }},
};

std::string hex16(std::uint64_t value) {
  char text[20];
  std::snprintf(text, sizeof text, "%016" PRIx64, value);
  return text;
}

// the checksum a check or repair records for its input: skeleton and every frame as the file stores it
// (the reader hands over each frame's hash of its stored bytes, as in the pipeline)
std::uint64_t input_checksum(const engine::MotionHeader& header, const engine::FrameBlock& frames) {
  engine::InputChecksum checksum;
  checksum.add_skeleton(header);
  std::vector<std::uint64_t> hashes(static_cast<std::size_t>(frames.count));
  engine::InputChecksum::hash_frames(frames, header.num_joints(), frames.begin, frames.count, hashes.data());
  for (const std::uint64_t hash : hashes) checksum.add_frame_hash(hash);
  return checksum.value();
}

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

std::string model_text(const engine::Params& p) {
  return "rho " + shortest_decimal(p.rho) + ", lambda " + shortest_decimal(p.lambda) + ", exclude depth " +
         std::to_string(p.exclude_depth) + (p.exclude_rest_overlaps ? ", rest overlaps excluded" : "");
}

std::string format_table(const engine::MotionMetrics& m, const CompareOptions& o, const engine::Params& params) {
  std::ostringstream out;
  char line[160];
  out << "compare " << o.original << " -> " << o.repaired << "\n";
  out << "  collision model: " << model_text(params) << "\n";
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

std::string number(double v) { return shortest_decimal(v); }

std::string format_json(const engine::MotionMetrics& m, const engine::Params& p) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"parameters\": {\"rho\": " << shortest_decimal(p.rho) << ", \"lambda\": " << shortest_decimal(p.lambda)
    << ", \"exclude_depth\": " << p.exclude_depth
    << ", \"exclude_rest_overlaps\": " << (p.exclude_rest_overlaps ? "true" : "false")
    << ", \"quat_norm_tolerance\": " << shortest_decimal(p.quat_norm_tolerance)
    << ", \"renormalize\": " << (p.renormalize ? "true" : "false") << "},\n";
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

// The collision model to judge with: the repair's recorded one, overridden by the flags given (then
// *overridden is set: the repair's own pair list no longer applies).
engine::Params collision_model(const CompareOptions& o, const io::Provenance& provenance, const std::string& repaired,
                               bool* overridden) {
  engine::Params params;
  const std::vector<std::string> recorded = io::apply_provenance_params(provenance, params);
  const engine::Params from_repair = params;
  for (const ModelFlag& m : kModelFlags) {
    if (o.command->get_option(m.flag)->count() == 0) continue;
    m.copy(o.params, params);
    const bool was_recorded = std::find(recorded.begin(), recorded.end(), m.field) != recorded.end();
    const bool changed = m.text(params) != m.text(from_repair);
    if (changed) *overridden = true;
    if (was_recorded && changed)
      spdlog::warn("{} {} overrides the {} {} that {} records: the repair is judged with a model it did not use", m.flag,
                   m.text(params), m.field, m.text(from_repair), repaired);
  }
  if (recorded.empty()) {
    spdlog::warn("{} records no repair parameters; comparing with the flags given (or defaults)", repaired);
    *overridden = true;
  }
  return params;
}

void run(CompareOptions& o) {
  o.checks.run();
  apply_verbosity(o.quiet, o.log_level);
  OutputPaths paths(o.force);
  paths.add_input(o.original, "the original file (the first argument)");
  paths.add_input(o.repaired, "the repaired file (the second argument)");
  paths.add_json_output(o.json);
  paths.check();
  io::preflight_hdf5_input(o.original);
  io::preflight_hdf5_input(o.repaired);
  io::Hdf5Reader first(o.original);
  io::Hdf5Reader second(o.repaired);
  // the two files must describe the same frames of the same body
  if (second.header().num_frames != first.header().num_frames || second.header().num_joints() != first.header().num_joints() ||
      second.header().clips.size() != first.header().clips.size() ||
      second.header().skeleton.joint_parent != first.header().skeleton.joint_parent)
    throw io::Error(io::ErrorKind::bad_data, o.repaired + ": not the same frames, joints and clips as " + o.original);
  engine::FrameBlock first_frames, second_frames;
  read_all(first, first_frames);
  read_all(second, second_frames);

  // which file is the repair of which: the repair's /provenance records its input's checksum
  const io::Provenance first_provenance = io::read_provenance(o.original);
  const io::Provenance second_provenance = io::read_provenance(o.repaired);
  const std::string first_sum = hex16(input_checksum(first.header(), first_frames));
  const std::string second_sum = hex16(input_checksum(second.header(), second_frames));
  bool swapped = false;
  if (second_provenance.is_repair()) {
    if (second_provenance.input_checksum() != first_sum &&
        !(first_provenance.is_repair() && first_provenance.input_checksum() == second_sum))
      throw io::Error(io::ErrorKind::bad_data,
                      o.repaired + ": is the repair of an input with checksum " + second_provenance.input_checksum() +
                          ", but " + o.original + " has checksum " + first_sum +
                          ": the two files are not original and repair of one another");
    swapped = second_provenance.input_checksum() != first_sum;
  } else if (first_provenance.is_repair()) {
    if (first_provenance.input_checksum() != second_sum)
      throw io::Error(io::ErrorKind::bad_data,
                      o.original + ": is the repair of an input with checksum " + first_provenance.input_checksum() +
                          ", but " + o.repaired + " has checksum " + second_sum +
                          ": the two files are not original and repair of one another");
    swapped = true;
  }
  // a robot's slides on their charts (engine/pipeline/slide_charts.hpp), so the metrics' FK moves them
  const engine::SlideCharts slides(first.header().skeleton);
  std::vector<float> kept;
  for (engine::FrameBlock* frames : {&first_frames, &second_frames}) slides.put_on(*frames, kept);
  CompareOptions named = o;
  if (swapped) {
    spdlog::warn("{} is the repair of {}: the files were given in swapped order; comparing {} -> {}", o.original,
                 o.repaired, o.repaired, o.original);
    std::swap(named.original, named.repaired);
  }
  const engine::MotionHeader& header = swapped ? second.header() : first.header();
  const engine::FrameBlock& before = swapped ? second_frames : first_frames;
  const engine::FrameBlock& after = swapped ? first_frames : second_frames;
  bool overridden = false;
  const engine::Params params = collision_model(o, swapped ? first_provenance : second_provenance, named.repaired, &overridden);

  // the repair's shapes (its /skeleton holds the radii it used, --shapes included) and, unless a flag
  // changed the model, the pairs it tested (/stats/pairs: its rules also depend on its data and flags)
  const engine::MotionHeader& model = swapped ? first.header() : second.header();
  engine::Skeleton base = engine::build_skeleton(model.skeleton, params);
  std::vector<engine::Skeleton> skeletons = engine::build_clip_skeletons(model, params);
  if (!overridden) {
    const io::StoredStats stored = io::read_stored_stats(named.repaired, io::FrameColumns::shape_only);
    io::use_stored_pairs(base, stored.pairs, named.repaired);
    for (engine::Skeleton& clip : skeletons) io::use_stored_pairs(clip, stored.pairs, named.repaired);
  }
  std::vector<engine::ClipRange> clips;
  for (std::size_t k = 0; k < header.clips.size(); ++k)
    clips.push_back({&skeletons[k], header.clips[k].start, header.clips[k].length});
  const std::vector<engine::EnergyParts> e_before = frame_energies(header, params, base, skeletons, before.local_rotation);
  const std::vector<engine::EnergyParts> e_after = frame_energies(header, params, base, skeletons, after.local_rotation);
  const engine::MotionMetrics m = engine::compare_motion(clips, header.num_joints(), before.local_rotation,
                                                         after.local_rotation, before.root_translation, e_before, e_after);
  if (!o.json.empty()) write_json_output(o.json, format_json(m, params));
  // with `--json -` standard output carries the JSON alone, so the table goes to stderr
  if (!o.quiet) std::fputs(format_table(m, named, params).c_str(), is_standard_output(o.json) ? stderr : stdout);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare a repaired dataset with its original: separation, rotation change, jitter");
  cmd->add_option("original", options->original, "The dataset before repair")->required();
  cmd->add_option("repaired", options->repaired, "The same dataset after repair")->required();
  cmd->add_option("--json", options->json, "Also write the metrics as JSON here (-: to standard output)");
  add_force_flag(*cmd, options->force);
  // the collision model: by default the one the repair recorded in its /provenance
  add_model_options(*cmd, options->params, options->checks);
  options->command = cmd;
  add_verbosity_options(*cmd, options->quiet, options->log_level);
  cmd->callback([options] { run(*options); });
}

}  // namespace declash::cli
