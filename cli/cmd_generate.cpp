// declash generate: a deterministic synthetic corpus (datasets/generator.hpp) written as HDF5.

#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "cli/commands.hpp"
#include "cli/common_options.hpp"
#include "cli/number_text.hpp"
#include "cli/output_paths.hpp"
#include "cli/progress.hpp"
#include "cli/robot_model_file.hpp"
#include "datasets/generator.hpp"
#include "datasets/robot_corpus.hpp"
#include "engine/pipeline/memory_frames.hpp"
#include "engine/pipeline/copy_frames.hpp"
#include "io/hdf5_writer.hpp"

namespace declash::cli {
namespace {

// One length of --depth: a decimal number of meters, or of millimetres / centimetres with "mm" / "cm".
double parse_length(const std::string& text, const std::string& whole) {
  double scale = 1.0;
  std::string number = text;
  auto ends_with = [&](const char* unit) {
    const std::string u(unit);
    return number.size() > u.size() && number.compare(number.size() - u.size(), u.size(), u) == 0;
  };
  if (ends_with("mm")) scale = 1e-3, number.resize(number.size() - 2);
  else if (ends_with("cm")) scale = 1e-2, number.resize(number.size() - 2);
  else if (ends_with("m")) number.resize(number.size() - 1);
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != number.size() || !std::isfinite(value))
    throw CLI::ValidationError("--depth must be MIN:MAX in meters (or with mm / cm), e.g. 0.1mm:2.5cm (got " +
                                              whole + ")");
  return value * scale;
}

// --depth MIN:MAX into meters, with the generator's bounds named
void parse_depth(const std::string& text, datasets::GeneratorOptions& g) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos)
    throw CLI::ValidationError("--depth must be MIN:MAX in meters (or with mm / cm), e.g. 0.1mm:2.5cm (got " +
                                              text + ")");
  g.min_depth = parse_length(text.substr(0, colon), text);
  g.max_depth = parse_length(text.substr(colon + 1), text);
  using Source = datasets::GeneratedSource;
  if (!(g.min_depth >= Source::kLowestDepth && g.min_depth <= g.max_depth && g.max_depth <= Source::kMaxDepth))
    throw CLI::ValidationError("--depth must satisfy " + shortest_decimal(Source::kLowestDepth) +
                                              " m <= MIN <= MAX <= " + shortest_decimal(Source::kMaxDepth) +
                                              " m (got " + text + ")");
}

struct GenerateOptions {
  std::string output;
  std::string skeleton = "smpl24";
  std::string model;  // a robot description: a joint-angle corpus of that robot
  std::int64_t frames = 100000;
  int clips = 20;
  std::uint64_t seed = 1;
  double colliding = 0.1;
  float fps = 30.0f;
  std::string compression = "none";
  std::string quat_order = "xyzw";
  std::int64_t chunk_frames = 1024;
  std::string depth = "0.003:0.06";  // MIN:MAX, meters (or with mm / cm)
  bool quiet = false;
  std::string log_level = "info";
  bool force = false;
  FlagChecks checks;
};

io::WriteOptions write_options(const GenerateOptions& o) {
  io::WriteOptions w;
  w.mode = io::WriteMode::frames;
  w.quat_order = *io::parse_quat_order(o.quat_order);
  w.layout.chunk_frames = o.chunk_frames;
  w.layout.gzip_level = o.compression == "gzip" ? 4 : -1;
  w.layout.shuffle = o.compression == "gzip";
  w.command = "generate";
  return w;
}

// --model: smooth joint-angle trajectories of the robot within its ranges, some driven into self-collision
void generate_robot(const GenerateOptions& o) {
  const io::RobotModel model = load_robot_model(o.model);
  datasets::RobotCorpusOptions r;
  r.frames = o.frames;
  r.clips = o.clips;
  r.seed = o.seed;
  r.colliding_fraction = o.colliding;
  r.fps = o.fps;
  datasets::GeneratorOptions g;
  parse_depth(o.depth, g);
  r.depth = std::sqrt(g.min_depth * g.max_depth);  // the middle of the log-uniform range
  datasets::RobotCorpus corpus;
  try {
    corpus = datasets::generate_robot_corpus(model.skeleton, r);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("generate", o.model + ": " + e.what());
  }
  const io::WriteOptions w = write_options(o);
  io::Hdf5Writer writer(o.output, corpus.data.header, w);
  Progress progress("generate", o.quiet);
  engine::MemorySource source(corpus.data, o.chunk_frames);
  engine::copy_frames(source, writer, 8 * o.chunk_frames,
                      [&](std::int64_t done, std::int64_t total) { progress.update(done, total); });
  progress.finish();
  std::int64_t colliding = 0, reached = 0;
  for (const datasets::RobotCollisionWindow& win : corpus.windows) {
    colliding += win.length;
    reached += win.reached < 0.0 ? 1 : 0;
    spdlog::debug("frames {}-{}: {} driven to {:.4f} m", win.start, win.start + win.length - 1, win.pair, win.reached);
  }
  if (!o.quiet)
    spdlog::info("wrote {}: {} frames in {} clips ({} from {}, seed {}, {} stretches of {} frames driven into collision, {} reached it)",
                 o.output, o.frames, o.clips, o.skeleton, o.model, o.seed, corpus.windows.size(), colliding, reached);
}

void generate(const GenerateOptions& o) {
  o.checks.run();
  apply_verbosity(o.quiet, o.log_level);
  const bool robot_model = o.skeleton != "smpl24" && o.skeleton != "robot";
  if (robot_model && o.model.empty())
    throw CLI::ValidationError("--skeleton " + o.skeleton + " needs --model FILE (the robot's URDF or MJCF)");
  if (!robot_model && !o.model.empty())
    throw CLI::ValidationError("--model needs --skeleton with the robot's name (g1, h1 or model), not " + o.skeleton);
  OutputPaths paths(o.force);
  if (!o.model.empty()) paths.add_input(o.model, "--model");
  paths.add_output(o.output, "-o");
  paths.check();
  if (robot_model) {
    generate_robot(o);
    return;
  }
  datasets::GeneratorOptions g;
  g.skeleton = o.skeleton == "robot" ? datasets::SkeletonKind::robot : datasets::SkeletonKind::smpl24;
  g.frames = o.frames;
  g.clips = o.clips;
  g.seed = o.seed;
  g.colliding_fraction = o.colliding;
  g.fps = o.fps;
  parse_depth(o.depth, g);
  std::unique_ptr<datasets::GeneratedSource> source;
  try {
    source = std::make_unique<datasets::GeneratedSource>(g);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("generate", e.what());
  }

  const io::WriteOptions w = write_options(o);
  io::Hdf5Writer writer(o.output, source->header(), w);
  Progress progress("generate", o.quiet);
  engine::copy_frames(*source, writer, 8 * o.chunk_frames,
                      [&](std::int64_t done, std::int64_t total) { progress.update(done, total); });
  progress.finish();
  if (!o.quiet)
    spdlog::info("wrote {}: {} frames in {} clips ({} skeleton, seed {}, about {:.0f} % colliding)", o.output, o.frames,
                 o.clips, o.skeleton, o.seed, 100.0 * o.colliding);
}

}  // namespace

void add_generate_command(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand("generate", "Write a deterministic synthetic corpus (same seed, same bytes)");
  cmd->add_option("-o,--output", o->output, "Output HDF5 file")->required();
  cmd->add_option("--skeleton", o->skeleton,
                  "smpl24 (SMPL-like, 24 joints), robot (H1-like humanoid), or g1 / h1 / model with --model: joint "
                  "angles of that robot")
      ->check(CLI::IsMember({"smpl24", "robot", "g1", "h1", "model"}))
      ->capture_default_str();
  cmd->add_option("--model", o->model, "Robot description (URDF or MJCF) for --skeleton g1 / h1 / model");
  cmd->add_option("--frames", o->frames, "Total frames")->capture_default_str();
  cmd->add_option("--clips", o->clips, "Number of clips")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  cmd->add_option("--colliding", o->colliding, "Fraction of frames pushed into self-collision")->capture_default_str();
  cmd->add_option("--fps", o->fps, "Frames per second of every clip")->capture_default_str();
  cmd->add_option("--compression", o->compression, "none or gzip (deflate + shuffle)")
      ->check(CLI::IsMember({"none", "gzip"}))
      ->capture_default_str();
  cmd->add_option("--quat-order", o->quat_order, "Quaternion order stored in the file")
      ->check(CLI::IsMember({"xyzw", "wxyz"}))
      ->capture_default_str();
  cmd->add_option("--depth", o->depth,
                  "MIN:MAX deepest penetration of the colliding stretches at full blend, log-uniform; meters, or "
                  "with mm / cm (e.g. 0.1mm:2.5cm); the ramps in and out are shallower")
      ->capture_default_str();
  cmd->add_option("--chunk-frames", o->chunk_frames, "HDF5 chunk length along frames")->capture_default_str();
  add_verbosity_options(*cmd, o->quiet, o->log_level);
  add_force_flag(*cmd, o->force);
  o->checks.at_least("--frames", o->frames, std::int64_t{1});
  o->checks.at_least("--clips", o->clips, 1);
  o->checks.within("--colliding", o->colliding, 0.0, 1.0);
  o->checks.greater_than("--fps", o->fps, 0.0f);
  o->checks.within("--chunk-frames", o->chunk_frames, std::int64_t{1}, std::int64_t{1} << 24);
  cmd->callback([o] { generate(*o); });
}

}  // namespace declash::cli
