// declash_array_check_rate FILE [--threads T] [--runs R] [--piece P] [CLI model flags...]
//
// The C++ reference for declash.check on in-memory arrays (issue 16): the same workload without Python.
// The whole /frames/local_rotation of FILE is read into one float32 wxyz array (the engine's own layout,
// so nothing is converted), the collision model is resolved as `declash check` resolves it (the CLI's
// defaults and flags, rigid-pair sampling included), and then, timed, BatchEngine::check runs over the
// whole array in a tbb::parallel_for over pieces of P frames (default 256, as the Python path cuts them)
// on T threads (default 2), writing status, energy and penetration per frame into result arrays.
// Not timed: reading the file, resolving the model, the arena and the engines (made once, reused).
// Unlike the Google Benchmark `check/smpl24` (8192 frames, cache-resident), the array is as large as the
// caller's, so the engine reads it from memory as declash.check does.
//
// Prints one JSON line per run: wall and CPU seconds (getrusage, the whole process), frames/s of each,
// and the colliding frame count (to compare with the Python run on the same file).

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/common_options.hpp"
#include "cli/model_options.hpp"
#include "engine/batch_engine.hpp"
#include "engine/skeleton.hpp"
#include "io/error.hpp"
#include "io/hdf5_reader.hpp"
#include "io/input_guard.hpp"

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return s(u.ru_utime) + s(u.ru_stime);
}

struct Worker {
  std::unique_ptr<declash::engine::BatchEngine> engine;
  std::vector<declash::engine::FrameStats> stats;
  std::vector<std::int64_t> hits;
};

}  // namespace

int main(int argc, char** argv) {
  using namespace declash;
  std::string path;
  int threads = 2;
  int runs = 5;
  std::int64_t piece = 256;
  cli::RunOptions options;
  cli::ModelOptions model_options;
  CLI::App app("the C++ reference for declash.check on in-memory arrays");
  app.add_option("file", path, "a declash file (declash generate)")->required();
  app.add_option("--runs", runs, "timed runs")->check(CLI::PositiveNumber);
  app.add_option("--piece", piece, "frames per parallel task")->check(CLI::PositiveNumber);
  cli::add_model_options(app, options.params, options.checks);
  cli::add_shape_options(app, model_options, options.checks);
  cli::add_repair_options(app, options, true);
  cli::add_logging_options(app, options);  // --threads, --batch-frames as the CLI has them
  options.threads = threads;
  options.log_level = "warn";
  CLI11_PARSE(app, argc, argv);
  threads = options.threads > 0 ? options.threads : threads;
  io::prepare_hdf5_library();
  try {
    cli::apply_run_options(options);
    io::Hdf5Reader reader(path);
    const engine::MotionHeader& header = reader.header();
    const std::int64_t frames = header.num_frames;
    const int joints = header.num_joints();
    engine::FrameBlock all;
    reader.read(0, frames, all);  // [N][J][4] wxyz float32
    cli::ResolvedModel model = cli::resolve_model(model_options, header.skeleton, options.params, true);
    cli::add_rigid_pairs(reader, model, options.params, options.threads);
    const engine::Skeleton skeleton =
        engine::build_skeleton(model.custom ? model.skeleton : header.skeleton, options.params, model.rules);

    const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
    const std::int64_t pieces = (frames + piece - 1) / piece;
    std::vector<std::uint8_t> status(static_cast<std::size_t>(frames));
    std::vector<float> energy(static_cast<std::size_t>(frames)), penetration(static_cast<std::size_t>(frames));
    tbb::task_arena arena(threads);
    std::vector<Worker> workers(static_cast<std::size_t>(arena.max_concurrency()));
    for (Worker& w : workers) {
      w.engine = std::make_unique<engine::BatchEngine>(options.params, joints, options.batch_frames);
      w.stats.resize(static_cast<std::size_t>(piece));
      w.hits.assign(static_cast<std::size_t>(skeleton.num_pairs()), 0);
    }
    auto run_piece = [&](std::int64_t k) {
      Worker& w = workers[static_cast<std::size_t>(tbb::this_task_arena::current_thread_index())];
      const std::int64_t begin = k * piece;
      const auto n = static_cast<std::size_t>(std::min(piece, frames - begin));
      const float* q = all.local_rotation.data() + static_cast<std::size_t>(begin) * per_frame;
      w.engine->check(skeleton, {q, n * per_frame}, {w.stats.data(), n}, w.hits);
      for (std::size_t f = 0; f < n; ++f) {
        const std::size_t i = static_cast<std::size_t>(begin) + f;
        status[i] = static_cast<std::uint8_t>(w.stats[f].status);
        energy[i] = w.stats[f].before.total;
        penetration[i] = w.stats[f].before.penetration;
      }
    };
    for (int r = 0; r < runs; ++r) {
      const double cpu0 = cpu_seconds();
      const auto wall0 = std::chrono::steady_clock::now();
      arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, pieces, 1),
                          [&](const tbb::blocked_range<std::int64_t>& range) {
                            for (std::int64_t k = range.begin(); k != range.end(); ++k) run_piece(k);
                          },
                          tbb::simple_partitioner{});
      });
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const double cpu = cpu_seconds() - cpu0;
      std::int64_t colliding = 0;
      for (const float e : energy) colliding += e > 0.0f ? 1 : 0;
      std::printf("{\"frames\": %lld, \"joints\": %d, \"pairs\": %d, \"threads\": %d, \"piece\": %lld, "
                  "\"wall_seconds\": %.6f, \"cpu_seconds\": %.6f, \"frames_per_second\": %.1f, "
                  "\"frames_per_cpu_second\": %.1f, \"colliding\": %lld}\n",
                  static_cast<long long>(frames), joints, skeleton.num_pairs(), threads, static_cast<long long>(piece),
                  wall, cpu, static_cast<double>(frames) / wall, static_cast<double>(frames) / cpu,
                  static_cast<long long>(colliding));
      std::fflush(stdout);
    }
  } catch (const io::Error& e) {
    std::fprintf(stderr, "declash_array_check_rate: %s\n", e.what());
    return static_cast<int>(e.kind());
  }
  return 0;
}
