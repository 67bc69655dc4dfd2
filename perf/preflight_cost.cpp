// declash_preflight_cost FILE [REPS]: what the preflight child (io/hdf5_preflight.hpp) costs on a file.
//
// Times, REPS times each (default 5), median reported: the preflight in both scopes (check's, and
// repair's with the copied objects), and for comparison the in-process open and close of the same file
// by io::Hdf5Reader (what every command does after the preflight). Prints one JSON line, seconds.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

#include "io/error.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/input_guard.hpp"

namespace {

double median_seconds(int reps, const std::function<void()>& run) {
  std::vector<double> seconds;
  for (int i = 0; i < reps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run();
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(seconds.begin(), seconds.end());
  return seconds[seconds.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: declash_preflight_cost FILE [REPS]\n");
    return 64;
  }
  const std::string path = argv[1];
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  declash::io::prepare_hdf5_library();
  try {
    std::int64_t frames = 0;
    std::size_t clips = 0;
    const double open = median_seconds(reps, [&] {
      const declash::io::Hdf5Reader reader(path);
      frames = reader.header().num_frames;
      clips = reader.header().clips.size();
    });
    const double reader_scope = median_seconds(reps, [&] { declash::io::preflight_hdf5_input(path); });
    const double copies_scope = median_seconds(
        reps, [&] { declash::io::preflight_hdf5_input(path, declash::io::PreflightScope::reader_and_copies); });
    std::printf("{\"file\": \"%s\", \"frames\": %lld, \"clips\": %zu, \"reps\": %d, \"open_seconds\": %.4f, "
                "\"preflight_seconds\": %.4f, \"preflight_with_copies_seconds\": %.4f}\n",
                path.c_str(), static_cast<long long>(frames), clips, reps, open, reader_scope, copies_scope);
  } catch (const declash::io::Error& e) {
    std::fprintf(stderr, "declash_preflight_cost: %s\n", e.what());
    return static_cast<int>(e.kind());
  }
  return 0;
}
