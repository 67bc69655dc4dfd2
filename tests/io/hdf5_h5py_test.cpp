// Real clients read what the writer produces: h5py (how users open the files) and h5dump (HDF5's own
// tool). Both are external programs; a test skips, saying why, where one is not installed.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/pipeline/run_pipeline.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"
#include "tests/io/hdf5_test_files.hpp"

namespace declash::io {
namespace {

using testing::TempDir;

// runs a shell command, returning its exit status and standard output
int run(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) output.append(buffer, n);
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// the first Python on this machine that can import h5py (a pyenv python3 may shadow Debian's), or ""
const std::string& python_with_h5py() {
  static const std::string found = [] {
    for (const char* candidate : {"python3", "/usr/bin/python3"}) {
      std::string ignored;
      if (run(std::string(candidate) + " -c 'import h5py' 2>/dev/null", ignored) == 0) return std::string(candidate);
    }
    return std::string();
  }();
  return found;
}

// A repaired file of known content: seed-42 SMPL-24 motion, xyzw, gzip 4, two clips.
struct Fixture {
  engine::MotionData data = testing::random_motion(42, {40, 25});
  TempDir dir;
  std::string path = dir.file("walk_repaired.h5");

  Fixture() {
    WriteOptions options;
    options.mode = WriteMode::repaired;
    options.quat_order = QuatOrder::xyzw;
    options.layout.chunk_frames = 16;
    options.layout.gzip_level = 4;
    options.command = "repair";
    options.input_name = "walk.h5";
    Hdf5Writer writer(path, data.header, options);
    std::vector<engine::FrameStats> stats(65);
    for (std::size_t f = 0; f < stats.size(); ++f)
      stats[f].status = f < 40 ? engine::FrameStatus::clean : engine::FrameStatus::repaired;
    engine::MemorySource source(data);
    engine::FrameBlock block;
    for (std::int64_t begin = 0; begin < 65; begin += 16) {
      const std::int64_t count = std::min<std::int64_t>(16, 65 - begin);
      source.read(begin, count, block);
      writer.write(block, std::span(stats).subspan(static_cast<std::size_t>(begin), static_cast<std::size_t>(count)));
    }
    engine::RunSummary summary;
    summary.repaired = true;
    summary.clips.resize(2);
    summary.clips[0].frames = 40;
    summary.clips[0].status_count[0] = 40;
    summary.clips[1].frames = 25;
    summary.clips[1].colliding_before = 25;
    summary.clips[1].status_count[1] = 25;
    writer.finish(summary);
  }
};

constexpr const char* kScript = R"(
import sys, h5py
f = h5py.File(sys.argv[1], "r")
rot = f["frames/local_rotation"]
print("rot_shape", *rot.shape)
print("rot_dtype", rot.dtype)
print("rot_chunks", *rot.chunks)
print("rot_compression", rot.compression, rot.compression_opts, rot.shuffle)
print("root_shape", *f["frames/root_translation"].shape)
print("format", f.attrs["format"], f.attrs["format_version"])
print("quat_order", f.attrs["quat_order"])
print("names", ",".join(f["skeleton/node_names"].asstr()[()]))
print("parents", ",".join(str(p) for p in f["skeleton/parent_indices"][()]))
print("clips", ",".join(f["clips/name"].asstr()[()]))
print("starts", ",".join(str(s) for s in f["clips/start"][()]))
print("q_3_5", *[repr(float(x)) for x in rot[3, 5]])
print("t_64", *[repr(float(x)) for x in f["frames/root_translation"][64]])
print("status_names", ",".join(f["stats/frames/status"].attrs["names"]))
print("status_40", f["stats/frames/status"][40])
print("masks_clean", ",".join(f["masks/clean"].asstr()[()]))
print("masks_repaired", ",".join(f["masks/repaired"].asstr()[()]))
print("masks_unresolved", len(f["masks/unresolved"]))
print("command", f["provenance"].attrs["command"])
)";

std::map<std::string, std::string> parse_lines(const std::string& output) {
  std::map<std::string, std::string> values;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    const std::size_t space = line.find(' ');
    if (space != std::string::npos) values[line.substr(0, space)] = line.substr(space + 1);
  }
  return values;
}

std::string joined(const std::vector<std::string>& parts) {
  std::string text;
  for (std::size_t i = 0; i < parts.size(); ++i) text += (i > 0 ? "," : "") + parts[i];
  return text;
}

TEST(Hdf5H5py, H5pyReadsShapesNamesAndValues) {
  const std::string python = python_with_h5py();
  if (python.empty()) GTEST_SKIP() << "no python3 on this machine can import h5py (Debian: python3-h5py)";
  const Fixture fixture;
  const std::string script = fixture.dir.file("check.py");
  std::ofstream(script) << kScript;
  std::string output;
  ASSERT_EQ(run(python + " " + script + " " + fixture.path + " 2>&1", output), 0) << output;
  const auto v = parse_lines(output);
  const engine::MotionData& data = fixture.data;

  EXPECT_EQ(v.at("rot_shape"), "65 24 4");
  EXPECT_EQ(v.at("rot_dtype"), "float32");
  EXPECT_EQ(v.at("rot_chunks"), "16 24 4");
  EXPECT_EQ(v.at("rot_compression"), "gzip 4 True");
  EXPECT_EQ(v.at("root_shape"), "65 3");
  EXPECT_EQ(v.at("format"), "declash.motion 1");
  EXPECT_EQ(v.at("quat_order"), "xyzw");
  EXPECT_EQ(v.at("names"), joined(data.header.skeleton.joint_name));
  EXPECT_EQ(v.at("parents").substr(0, 9), "-1,0,0,0,");
  EXPECT_EQ(v.at("clips"), "subject_0_walk,subject_1_walk");
  EXPECT_EQ(v.at("starts"), "0,40");

  // values: Python's repr of the widened float32 parses back to the same double; xyzw order in the file
  std::istringstream q(v.at("q_3_5"));
  const float* wxyz = &data.frames.local_rotation[4 * (3 * 24 + 5)];
  for (int c : {1, 2, 3, 0}) {
    double value = 0.0;
    q >> value;
    EXPECT_EQ(value, static_cast<double>(wxyz[c])) << "component " << c;
  }
  std::istringstream t(v.at("t_64"));
  for (int c = 0; c < 3; ++c) {
    double value = 0.0;
    t >> value;
    EXPECT_EQ(value, static_cast<double>(data.frames.root_translation[3 * 64 + c]));
  }
  EXPECT_EQ(v.at("status_names"), "clean,repaired,reduced,unchanged,invalid,smoothed");
  EXPECT_EQ(v.at("status_40"), "1");
  EXPECT_EQ(v.at("masks_clean"), "subject_0_walk");
  EXPECT_EQ(v.at("masks_repaired"), "subject_1_walk");
  EXPECT_EQ(v.at("masks_unresolved"), "0");
  EXPECT_EQ(v.at("command"), "repair");
}

TEST(Hdf5H5py, H5pyWrittenFileIsReadBack) {
  const std::string python = python_with_h5py();
  if (python.empty()) GTEST_SKIP() << "no python3 on this machine can import h5py (Debian: python3-h5py)";
  // h5py's own defaults: vlen str datasets, int64 indices, float64 translations, contiguous frames
  TempDir dir;
  const std::string path = dir.file("from_h5py.h5");
  const std::string script = dir.file("write.py");
  std::ofstream(script) << R"(
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "w") as f:
    f.attrs["format"] = "declash.motion"
    f.attrs["format_version"] = 1
    f.attrs["quat_order"] = "wxyz"
    f["skeleton/node_names"] = ["root", "spine", "head", "arm", "hand"]
    f["skeleton/parent_indices"] = np.array([-1, 0, 1, 1, 3])
    f["skeleton/local_translation"] = np.array([[0, 1, 0], [0, .2, 0], [0, .3, 0], [.2, 0, 0], [.25, 0, 0]])
    f["clips/name"] = ["a", "b"]
    f["clips/start"] = np.array([0, 3])
    f["clips/length"] = np.array([3, 4])
    f["clips/fps"] = np.array([30.0, 60.0])
    q = np.zeros((7, 5, 4)); q[..., 0] = 1; q[2, 3] = [0, 1, 0, 0]
    f["frames/local_rotation"] = q
    f["frames/root_translation"] = np.arange(21.0).reshape(7, 3)
)";
  std::string output;
  ASSERT_EQ(run(python + " " + script + " " + path + " 2>&1", output), 0) << output;
  Hdf5Reader reader(path);
  EXPECT_EQ(reader.quat_order(), QuatOrder::wxyz);
  EXPECT_EQ(reader.header().skeleton.joint_name, (std::vector<std::string>{"root", "spine", "head", "arm", "hand"}));
  EXPECT_EQ(reader.header().clips[1].start, 3);
  EXPECT_EQ(reader.header().clips[1].fps, 60.0f);
  engine::FrameBlock block;
  reader.read(2, 2, block);
  EXPECT_EQ(block.local_rotation[4 * 3 + 1], 1.0f);  // frame 2, joint 3: x = 1
  EXPECT_EQ(block.local_rotation[4 * 3 + 0], 0.0f);
  EXPECT_EQ(block.root_translation[3], 9.0f);          // frame 3, x
}

// An h5py file as numpy writes it (float64 everywhere, full-precision unit quaternions, a pose with a
// forearm folded through the neck in frame 4), repaired with the seed method (no temporal falloff):
// h5py reads float64 back, every frame the run kept clean equal to the input bit for bit
// (np.array_equal on float64), and the colliding frame changed.
TEST(Hdf5H5py, H5pyFloat64FileIsRepairedAsFloat64) {
  const std::string python = python_with_h5py();
  if (python.empty()) GTEST_SKIP() << "no python3 on this machine can import h5py (Debian: python3-h5py)";
  TempDir dir;
  const std::string input = dir.file("numpy.h5"), output = dir.file("numpy.repaired.h5");
  const std::string write_script = dir.file("write.py"), check_script = dir.file("check.py");
  std::ofstream(write_script) << R"(
import sys, h5py, numpy as np
rng = np.random.default_rng(3)
with h5py.File(sys.argv[1], "w") as f:
    f.attrs["format"] = "declash.motion"
    f.attrs["format_version"] = 1
    f.attrs["quat_order"] = "wxyz"
    f["skeleton/node_names"] = ["root", "spine", "head", "shoulder", "elbow", "hand"]
    f["skeleton/parent_indices"] = np.array([-1, 0, 1, 1, 3, 4])
    f["skeleton/local_translation"] = np.array([[0, 1, 0], [0, .3, 0], [0, .25, 0], [.2, 0, 0], [.3, 0, 0], [.6, 0, 0]])
    f["clips/name"] = ["a"]
    f["clips/start"] = np.array([0])
    f["clips/length"] = np.array([8])
    f["clips/fps"] = np.array([30.0])
    q = np.zeros((8, 6, 4)); q[..., 0] = 1
    q += rng.normal(0, 1e-3, q.shape)          # small full-precision wobbles: arm stays out to the side
    c, s = np.cos(1.48), np.sin(1.48)          # frame 4: the elbow folds the forearm through the neck
    q[4, 4] = [c, 0, 0, s]
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    f["frames/local_rotation"] = q
    f["frames/root_translation"] = rng.normal(0, 1, (8, 3))
)";
  std::ofstream(check_script) << R"(
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
qa, qb = a["frames/local_rotation"][()], b["frames/local_rotation"][()]
status = b["stats/frames/status"][()]
print("dtype", b["frames/local_rotation"].dtype, b["frames/root_translation"].dtype)
print("clean_equal", bool(np.array_equal(qa[status == 0], qb[status == 0])), int((status == 0).sum()))
print("root_equal", bool(np.array_equal(a["frames/root_translation"][()], b["frames/root_translation"][()])))
print("frame4_changed", bool(not np.array_equal(qa[4], qb[4])), int(status[4]))
)";
  std::string out;
  ASSERT_EQ(run(python + " " + write_script + " " + input + " 2>&1", out), 0) << out;
  {
    Hdf5Reader reader(input);
    WriteOptions options;
    options.mode = WriteMode::repaired;
    Hdf5Writer writer(output, reader, options);
    engine::PipelineOptions pipeline;
    pipeline.repair = true;
    engine::Params params;
    params.method = engine::Method::seed;
    engine::run_pipeline(reader, writer, params, pipeline);
  }
  ASSERT_EQ(run(python + " " + check_script + " " + input + " " + output + " 2>&1", out), 0) << out;
  const auto v = parse_lines(out);
  EXPECT_EQ(v.at("dtype"), "float64 float64");
  EXPECT_EQ(v.at("clean_equal"), "True 7") << out;
  EXPECT_EQ(v.at("root_equal"), "True");
  EXPECT_EQ(v.at("frame4_changed").substr(0, 4), "True") << out;
}

TEST(Hdf5H5py, H5dumpAcceptsTheFile) {
  std::string output;
  if (run("command -v h5dump", output) != 0) GTEST_SKIP() << "h5dump is not installed (Debian: hdf5-tools)";
  const Fixture fixture;
  ASSERT_EQ(run("h5dump -H " + fixture.path + " 2>&1", output), 0) << output;
  EXPECT_NE(output.find("DATASET \"local_rotation\""), std::string::npos) << output;
  EXPECT_NE(output.find("DATASET \"energy_before\""), std::string::npos);
  EXPECT_NE(output.find("CSET H5T_CSET_UTF8"), std::string::npos);
  EXPECT_EQ(output.find("ERROR"), std::string::npos) << output;
}

}  // namespace
}  // namespace declash::io
