#pragma once
// What each fuzz target does with one input, shared by the libFuzzer entry points (fuzz_bvh.cpp,
// fuzz_hdf5.cpp) and by the regression replay test (tests/reliability/fuzz_regressions_test.cpp), so
// a crashing input kept in tests/fuzz/regressions/ is replayed through exactly the code that found it.
// The contract under test: any input either parses or throws io::Error; nothing else escapes, nothing
// crashes, and the results that come back are finite.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "engine/skeleton.hpp"
#include "io/bvh_reader.hpp"
#include "io/error.hpp"
#include "io/hdf5_reader.hpp"
#include "io/robot/joint_csv.hpp"

namespace declash::fuzz {

// abort() so that libFuzzer (and a test) sees a broken promise as a crash
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz contract broken: %s\n", what);
    std::abort();
  }
}

// BVH text through parse_bvh and convert_bvh in centimeters. Returns true when it was accepted.
inline bool run_bvh_input(std::string_view text) {
  try {
    const io::BvhDocument doc = io::parse_bvh(text, "fuzz.bvh");
    require(doc.num_channels > 0 && doc.frame_time > 0.0 && std::isfinite(doc.frame_time), "document header");
    require(doc.values.size() == static_cast<std::size_t>(doc.num_frames) * static_cast<std::size_t>(doc.num_channels),
            "values size");
    const io::BvhClip clip = io::convert_bvh(doc, io::centimeters());
    require(engine::validate_skeleton(clip.skeleton).empty(), "converted skeleton is valid");
    const std::size_t joints = clip.skeleton.joint_parent.size();
    require(clip.local_rotation.size() == static_cast<std::size_t>(clip.num_frames) * joints * 4, "rotation size");
    for (std::size_t i = 0; i + 3 < clip.local_rotation.size(); i += 4) {
      const float* q = &clip.local_rotation[i];
      double sum = 0.0;
      for (int c = 0; c < 4; ++c) sum += static_cast<double>(q[c]) * static_cast<double>(q[c]);
      const double n = std::sqrt(sum);
      require(std::abs(n - 1.0) < 1e-3, "converted quaternions are unit");
    }
    return true;
  } catch (const io::Error&) {
    return false;  // a clear refusal is the other allowed outcome
  }
}

// The input's bytes as a file, opened by Hdf5Reader (full layout validation), then its first, middle
// and last frames read. Returns true when the file was accepted and every read succeeded.
inline bool run_hdf5_input(const std::uint8_t* data, std::size_t size) {
  // one file per process, rewritten for every input
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir != nullptr ? dir : "/tmp") + "/declash-fuzz-" + std::to_string(::getpid()) + ".h5";
  }();
  std::FILE* file = std::fopen(path.c_str(), "wb");
  require(file != nullptr, "cannot write the scratch file");
  if (size > 0) require(std::fwrite(data, 1, size, file) == size, "short write of the scratch file");
  std::fclose(file);
  try {
    io::Hdf5Reader reader(path);
    const engine::MotionHeader& header = reader.header();
    require(engine::validate_skeleton(header.skeleton).empty(), "accepted skeleton is valid");
    engine::FrameBlock block;
    const std::int64_t n = header.num_frames;
    for (const std::int64_t begin : {std::int64_t{0}, n / 2, n - 1}) {
      if (begin < 0 || begin >= n) continue;
      const std::int64_t count = std::min<std::int64_t>(4, n - begin);
      reader.read(begin, count, block);
      require(block.count == count, "block size");
      for (const float t : block.root_translation) require(std::isfinite(t), "root translations are finite");
    }
    return true;
  } catch (const io::Error&) {
    return false;
  }
}

// Joint-angle CSV text (io/robot/joint_csv) for a robot of 0-31 joints (the first byte's low bits): it
// parses or is refused; a parsed file's values are finite, every kept row writes back as itself, and a
// row formatted afresh reads back to the same doubles. Returns true when it was accepted.
inline bool run_robot_csv_input(std::string_view bytes) {
  if (bytes.empty()) return false;
  const int joints = static_cast<unsigned char>(bytes[0]) & 31;
  try {
    const io::JointCsvText t = io::parse_joint_csv(bytes.substr(1), joints, "fuzz.csv");
    require(t.width == 7 + joints && t.frames > 0, "width and frames");
    require(t.values.size() == static_cast<std::size_t>(t.frames) * static_cast<std::size_t>(t.width), "values size");
    require(t.lines.size() == static_cast<std::size_t>(t.frames), "one kept line per frame");
    for (const double v : t.values) require(std::isfinite(v), "values are finite");
    const std::vector<std::uint8_t> none(static_cast<std::size_t>(t.width), 0);
    std::string fresh;
    for (std::int64_t f = 0; f < t.frames; ++f) {
      const double* row = t.values.data() + f * t.width;
      require(io::joint_csv_row(t.lines[static_cast<std::size_t>(f)], row, none, t.width) == t.lines[static_cast<std::size_t>(f)],
              "a kept row writes back as itself");
      (fresh += io::joint_csv_row({}, row, {}, t.width)) += '\n';
    }
    const io::JointCsvText back = io::parse_joint_csv(fresh, joints, "fresh.csv");
    require(back.values == t.values, "formatted rows read back to the same values");
    return true;
  } catch (const io::Error&) {
    return false;
  }
}

}  // namespace declash::fuzz
