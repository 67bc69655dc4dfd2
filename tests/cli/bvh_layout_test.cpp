// BVH round trips through the binary keep the source's layout (/source/bvh, io/bvh_source.hpp):
// import then export gives back each file byte for byte (generated rigs of several layouts and every
// real clip under DECLASH_SHARED_DATA), a repair carries the layout to its output so the repaired file
// exports in it too (untouched frames as written, repaired ones rewritten and still collision free),
// and an import never writes over a BVH file it reads.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "io/hdf5_reader.hpp"
#include "tests/io/bvh_layout_rigs.hpp"
#include "tests/support/declash_run.hpp"
#include "tests/support/process.hpp"

namespace declash {
namespace {

namespace fs = std::filesystem;
using test::ProcessResult;
using test::read_bytes;
using test::run_declash_binary;
using test::ScratchDir;
using test::write_bytes;

ProcessResult declash(const std::vector<std::string>& args) { return run_declash_binary(args); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    lines.push_back(text.substr(pos, end - pos));
    pos = end + 1;
  }
  return lines;
}

engine::FrameBlock all_frames(const std::string& file) {
  io::Hdf5Reader reader(file);
  engine::FrameBlock frames;
  reader.read(0, reader.header().num_frames, frames);
  return frames;
}

TEST(BvhLayout, GeneratedLayoutsComeBackByteForByteThroughTheBinary) {
  const ScratchDir dir("bvh-layout");
  fs::create_directories(dir / "rigs");
  const std::vector<bvh_layouts::Rig> rigs = bvh_layouts::layout_rigs(30);
  for (const bvh_layouts::Rig& rig : rigs) write_bytes(dir / "rigs" / (rig.name + ".bvh"), rig.text);
  // three topologies: one dataset each, in a folder
  ProcessResult r = declash({"import", "bvh", dir.file("rigs"), "-o", dir.file("by/"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::size_t exported = 0;
  for (const auto& entry : fs::directory_iterator(dir / "by")) {
    const std::string out = dir.file("out_" + entry.path().stem().string());
    r = declash({"export", "bvh", entry.path().string(), "-o", out, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const auto& bvh : fs::directory_iterator(out)) {
      SCOPED_TRACE(bvh.path().string());
      // a folder input names each clip by its path relative to the folder: the file name here
      const fs::path source = dir / "rigs" / bvh.path().filename();
      ASSERT_TRUE(fs::exists(source)) << source;
      EXPECT_EQ(read_bytes(bvh.path()), read_bytes(source));
      ++exported;
    }
  }
  EXPECT_EQ(exported, rigs.size());
  // --canonical still writes declash's own layout
  const fs::path one = *fs::directory_iterator(dir / "by");
  r = declash({"export", "bvh", one.string(), "-o", dir.file("canonical/"), "--canonical", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& bvh : fs::directory_iterator(dir / "canonical"))
    EXPECT_NE(read_bytes(bvh.path()).find("CHANNELS 3 Zrotation Yrotation Xrotation"), std::string::npos);
}

TEST(BvhLayout, EveryRealClipComesBackByteForByte) {
  const fs::path real = DECLASH_SHARED_DATA;
  if (!fs::is_directory(real)) GTEST_SKIP() << "no real data folder at " << real;
  const ScratchDir dir("bvh-layout-real");
  std::size_t compared = 0;
  // the units of SOURCES.md: CMU-derived files about 0.056 m per unit, PyMO's sample inches
  for (const auto& [folder, unit] : std::vector<std::pair<std::string, std::string>>{
           {"bandai", "cm"}, {"cmu", "0.056"}, {"pymo", "in"}, {"xia", "0.056"}}) {
    SCOPED_TRACE(folder);
    if (!fs::is_directory(real / folder)) {
      ADD_FAILURE() << "missing " << (real / folder);
      continue;
    }
    const std::string h5 = dir.file(folder + ".h5");
    ProcessResult r = declash({"import", "bvh", (real / folder).string(), "-o", h5, "--unit", unit, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = declash({"export", "bvh", h5, "-o", dir.file(folder + "_out/"), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const auto& entry : fs::directory_iterator(real / folder)) {
      if (entry.path().extension() != ".bvh") continue;
      SCOPED_TRACE(entry.path().string());
      const std::string back = read_bytes(dir / (folder + "_out") / entry.path().filename());
      const std::string source = read_bytes(entry.path());
      EXPECT_EQ(back.substr(0, back.find("MOTION")), source.substr(0, source.find("MOTION"))) << "the hierarchy";
      EXPECT_TRUE(back == source) << "the file, byte for byte";
      ++compared;
    }
  }
  EXPECT_GE(compared, 9u);
}

TEST(BvhLayout, ARepairCarriesTheLayoutAndExportsInIt) {
  const ScratchDir dir("bvh-layout-repair");
  ASSERT_EQ(declash({"generate", "-o", dir.file("g.h5"), "--frames", "400", "--clips", "1", "--seed", "3",
                     "--colliding", "0.3", "-q"}).exit_code, 0);
  ASSERT_EQ(declash({"export", "bvh", dir.file("g.h5"), "-o", dir.file("g.bvh"), "-q"}).exit_code, 0);
  ASSERT_EQ(declash({"import", "bvh", dir.file("g.bvh"), "-o", dir.file("gi.h5"), "-q"}).exit_code, 0);
  ProcessResult r = declash({"repair", dir.file("gi.h5"), "-o", dir.file("r.h5"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = declash({"export", "bvh", dir.file("r.h5"), "-o", dir.file("r.bvh")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("source layout"), std::string::npos) << r.err;

  const std::string source = read_bytes(dir / "g.bvh"), back = read_bytes(dir / "r.bvh");
  ASSERT_EQ(back.substr(0, back.find("MOTION")), source.substr(0, source.find("MOTION")));
  const std::vector<std::string> want = lines_of(source), got = lines_of(back);
  ASSERT_EQ(got.size(), want.size());
  const engine::FrameBlock before = all_frames(dir.file("gi.h5")), after = all_frames(dir.file("r.h5"));
  const std::size_t frames = static_cast<std::size_t>(before.count), per_frame = before.local_rotation.size() / frames;
  const std::size_t first = want.size() - frames;
  std::size_t changed = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    const bool same = std::equal(before.local_rotation.begin() + f * per_frame, before.local_rotation.begin() + (f + 1) * per_frame,
                                 after.local_rotation.begin() + f * per_frame);
    changed += same ? 0 : 1;
    if (same) EXPECT_EQ(got[first + f], want[first + f]) << "frame " << f << " is untouched: its line as written";
    else EXPECT_NE(got[first + f], want[first + f]) << "frame " << f << " was repaired";
  }
  EXPECT_GT(changed, 10u);

  // the exported repair reads back as the repaired motion, still collision free
  ASSERT_EQ(declash({"import", "bvh", dir.file("r.bvh"), "-o", dir.file("rr.h5"), "-q"}).exit_code, 0);
  const engine::FrameBlock reread = all_frames(dir.file("rr.h5"));
  ASSERT_EQ(reread.local_rotation.size(), after.local_rotation.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < after.local_rotation.size(); i += 4) {
    const float* a = &after.local_rotation[i];
    const float* b = &reread.local_rotation[i];
    worst = std::max(worst, Eigen::Quaterniond(a[0], a[1], a[2], a[3]).angularDistance(Eigen::Quaterniond(b[0], b[1], b[2], b[3])));
  }
  EXPECT_LT(worst, 1e-5);
  r = declash({"check", dir.file("rr.h5"), "--json", "-", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // the repair ends each frame just clear (the least-change relaxation stops at E = 0), and the BVH text
  // rounds every angle to the file's decimals: contacts may come back, but no deeper than the tolerance
  EXPECT_LE(test::json_field(r.out, "max_penetration_before"), 1e-4) << r.out;
}

TEST(BvhLayout, ImportRefusesAnOutputThatIsOneOfTheFilesItReads) {
  const ScratchDir dir("bvh-layout-inputs");
  fs::create_directories(dir / "in");
  const bvh_layouts::Rig rig = bvh_layouts::layout_rigs(5).front();
  write_bytes(dir / "in" / "a.bvh", rig.text);
  const ProcessResult r = declash({"import", "bvh", dir.file("in"), "-o", dir.file("in/a.bvh"), "--force"});
  EXPECT_EQ(r.exit_code, 64) << r.err;
  EXPECT_NE(r.err.find("a.bvh"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("BVH file found"), std::string::npos) << r.err;
  EXPECT_EQ(read_bytes(dir / "in" / "a.bvh"), rig.text);
}

TEST(BvhLayout, ExportInAnotherUnitThanTheImportsWritesDeclashsLayout) {
  const ScratchDir dir("bvh-layout-unit");
  const bvh_layouts::Rig rig = bvh_layouts::layout_rigs(5).front();
  write_bytes(dir / "a.bvh", rig.text);
  ASSERT_EQ(declash({"import", "bvh", dir.file("a.bvh"), "-o", dir.file("a.h5"), "-q"}).exit_code, 0);
  ProcessResult r = declash({"export", "bvh", dir.file("a.h5"), "-o", dir.file("same.bvh"), "--unit", "cm", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_bytes(dir / "same.bvh"), rig.text);
  r = declash({"export", "bvh", dir.file("a.h5"), "-o", dir.file("m.bvh"), "--unit", "m"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("differs from the unit the files were imported with"), std::string::npos) << r.err;
  EXPECT_NE(read_bytes(dir / "m.bvh").find("CHANNELS 3 Zrotation Yrotation Xrotation"), std::string::npos);
}

}  // namespace
}  // namespace declash
