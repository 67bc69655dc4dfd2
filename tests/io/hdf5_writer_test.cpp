#include "io/hdf5_writer.hpp"

#include <gtest/gtest.h>
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>

#include "io/error.hpp"
#include "tests/io/hdf5_test_files.hpp"

namespace declash::io {
namespace {

using testing::RawFile;
using testing::RawReader;
using testing::TempDir;

using testing::ScopedEpoch;

// Per-frame statistics with distinct, exactly representable values: frame f gets f/8 etc.
std::vector<engine::FrameStats> frame_stats(std::int64_t frames) {
  std::vector<engine::FrameStats> stats(static_cast<std::size_t>(frames));
  for (std::size_t f = 0; f < stats.size(); ++f) {
    const float x = static_cast<float>(f) / 8.0f;
    stats[f].before = {x + 0.5f, x + 0.25f, 2 * x + 0.75f, x / 4};
    stats[f].after = {x / 2, x / 16, x / 2 + x / 16, x / 32};
    stats[f].steps = static_cast<std::int32_t>(f % 121);
    stats[f].status = static_cast<engine::FrameStatus>(f % engine::kFrameStatusCount);
  }
  return stats;
}

// A summary for four clips, one of each mask outcome: clean, repaired, unresolved (a reduced frame) and
// unresolved (an invalid frame but no collision).
engine::RunSummary summary_for(const engine::MotionHeader& header) {
  engine::RunSummary s;
  s.repaired = true;
  s.params.steps = 77;
  s.params.rho = 0.0375f;
  s.params.renormalize = true;
  s.input_checksum = 0x00c0ffee12345678ull;
  s.broadphase = {123456789012, 42};
  s.rest_excluded_pairs = {"L_Hip ~ R_Hip"};
  s.pairs = {{"L_Knee ~ R_Knee", false, 4, 5, 7, 1}, {"L_Hip-L_Knee ~ R_Hip-R_Knee", true, 4, 5, 9, 0}};
  for (std::size_t k = 0; k < header.clips.size(); ++k) {
    engine::ClipSummary c;
    c.frames = header.clips[k].length;
    c.status_count[0] = c.frames;
    const std::size_t outcome = k % 4;
    if (outcome == 1) c.colliding_before = 3, c.status_count[1] = 3, c.status_count[0] -= 3;
    if (outcome == 2) c.colliding_before = 2, c.colliding_after = 1, c.status_count[1] = 1, c.status_count[2] = 1, c.status_count[0] -= 2;
    if (outcome == 3) c.status_count[4] = 1, c.status_count[0] -= 1;
    c.energy_before = 0.125 * static_cast<double>(k) + 1e-12;
    c.energy_after = 0.0625 * static_cast<double>(k);
    c.max_penetration_before = 0.01f * static_cast<float>(k);
    c.max_penetration_after = 0.001f * static_cast<float>(k);
    s.clips.push_back(c);
  }
  return s;
}

// Writes every frame in blocks of `block_frames`, with their stats.
void write_all(Hdf5Writer& writer, const engine::MotionData& data, const std::vector<engine::FrameStats>& stats,
               std::int64_t block_frames) {
  engine::MemorySource source(data);
  engine::FrameBlock block;
  for (std::int64_t begin = 0; begin < data.header.num_frames; begin += block_frames) {
    const std::int64_t count = std::min(block_frames, data.header.num_frames - begin);
    source.read(begin, count, block);
    writer.write(block, std::span(stats).subspan(static_cast<std::size_t>(begin), static_cast<std::size_t>(count)));
  }
}

// Reads a whole file back through the reader.
engine::MotionData read_all(const Hdf5Reader& reader_const) {
  auto& reader = const_cast<Hdf5Reader&>(reader_const);
  engine::MotionData data;
  data.header = reader.header();
  reader.read(0, data.header.num_frames, data.frames);
  return data;
}

void expect_same_motion(const engine::MotionData& got, const engine::MotionData& want) {
  EXPECT_EQ(got.header.skeleton.joint_name, want.header.skeleton.joint_name);
  EXPECT_EQ(got.header.skeleton.joint_parent, want.header.skeleton.joint_parent);
  EXPECT_EQ(got.header.skeleton.joint_offset, want.header.skeleton.joint_offset);
  EXPECT_EQ(got.header.skeleton.joint_radius, want.header.skeleton.joint_radius);
  EXPECT_EQ(got.header.skeleton.bone_radius, want.header.skeleton.bone_radius);
  EXPECT_EQ(got.header.clip_joint_offset, want.header.clip_joint_offset);
  EXPECT_EQ(got.header.num_frames, want.header.num_frames);
  ASSERT_EQ(got.header.clips.size(), want.header.clips.size());
  for (std::size_t k = 0; k < got.header.clips.size(); ++k) {
    EXPECT_EQ(got.header.clips[k].name, want.header.clips[k].name);
    EXPECT_EQ(got.header.clips[k].start, want.header.clips[k].start);
    EXPECT_EQ(got.header.clips[k].length, want.header.clips[k].length);
    EXPECT_EQ(got.header.clips[k].fps, want.header.clips[k].fps);
  }
  EXPECT_EQ(got.frames.local_rotation, want.frames.local_rotation);
  EXPECT_EQ(got.frames.root_translation, want.frames.root_translation);
}

WriteOptions frames_options(QuatOrder order, int gzip, std::int64_t chunk) {
  WriteOptions o;
  o.mode = WriteMode::frames;
  o.quat_order = order;
  o.layout.chunk_frames = chunk;
  o.layout.gzip_level = gzip;
  o.command = "generate";
  return o;
}

TEST(Hdf5Writer, RoundTripsThroughTheReader) {
  const std::uint32_t seed = 21;
  SCOPED_TRACE("seed " + std::to_string(seed));
  engine::MotionData data = testing::random_motion(seed, {45, 0, 70}, true);
  data.header.skeleton.joint_radius.assign(24, 0.03f);
  // capsule radii of their own (format v1's optional /skeleton/capsule_radius) round-trip too
  data.header.skeleton.bone_radius.assign(24, 0.02f);
  data.header.skeleton.bone_radius[5] = 0.0625f;
  data.header.clips[1].name = "caf\u00e9_\u00fcber";  // non-ASCII UTF-8 survives
  TempDir dir;
  for (QuatOrder order : {QuatOrder::xyzw, QuatOrder::wxyz}) {
    for (int gzip : {-1, 3}) {
      SCOPED_TRACE(std::string(quat_order_name(order)) + " gzip " + std::to_string(gzip));
      const std::string path = dir.file("out.h5");
      {
        Hdf5Writer writer(path, data.header, frames_options(order, gzip, 32));
        write_all(writer, data, frame_stats(data.header.num_frames), 19);
        writer.finish(engine::RunSummary{});
      }
      const Hdf5Reader reader(path);
      expect_same_motion(read_all(reader), data);
      EXPECT_EQ(reader.quat_order(), order);
      EXPECT_EQ(reader.layout().chunk_frames, 32);
      EXPECT_EQ(reader.layout().gzip_level, gzip);
      EXPECT_EQ(reader.layout().shuffle, gzip >= 0);

      // the stored component order, checked without the reader: frame 3, joint 5
      const RawReader raw(path);
      const std::vector<double> stored = raw.numbers("/frames/local_rotation");
      const float* q = &data.frames.local_rotation[4 * (3 * 24 + 5)];
      const double* s = &stored[4 * (3 * 24 + 5)];
      if (order == QuatOrder::xyzw) {
        EXPECT_EQ(s[0], q[1]); EXPECT_EQ(s[1], q[2]); EXPECT_EQ(s[2], q[3]); EXPECT_EQ(s[3], q[0]);
      } else {
        EXPECT_EQ(s[0], q[0]); EXPECT_EQ(s[1], q[1]); EXPECT_EQ(s[2], q[2]); EXPECT_EQ(s[3], q[3]);
      }
      EXPECT_EQ(raw.string_attribute("/", "quat_order"), std::vector<std::string>{quat_order_name(order)});
      EXPECT_EQ(raw.string_attribute("/", "format"), std::vector<std::string>{"declash.motion"});
      EXPECT_EQ(raw.number_attribute("/", "format_version"), 1.0);
      EXPECT_FALSE(raw.exists("/stats"));
      EXPECT_FALSE(raw.exists("/masks"));
    }
  }
}

TEST(Hdf5Writer, StringsAreVariableLengthUtf8) {
  const engine::MotionData data = testing::random_motion(22, {5, 6});
  TempDir dir;
  const std::string path = dir.file("out.h5");
  {
    Hdf5Writer writer(path, data.header, frames_options(QuatOrder::xyzw, -1, 8));
    write_all(writer, data, frame_stats(11), 11);
    writer.finish(engine::RunSummary{});
  }
  // RawReader::strings fails the test unless the type is variable-length UTF-8
  const RawReader raw(path);
  EXPECT_EQ(raw.strings("/skeleton/node_names"), data.header.skeleton.joint_name);
  EXPECT_EQ(raw.strings("/clips/name"), (std::vector<std::string>{"subject_0_walk", "subject_1_walk"}));
  EXPECT_EQ(raw.string_attribute("/provenance", "command"), std::vector<std::string>{"generate"});
}

TEST(Hdf5Writer, DerivedFileKeepsQuatOrderChunkingFiltersAndFloat64) {
  const std::uint32_t seed = 23;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const engine::MotionData data = testing::random_motion(seed, {50, 31});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::wxyz, H5T_IEEE_F64LE);
  for (const char* name : {"/frames/local_rotation", "/frames/root_translation"}) {
    raw.dataset(name).chunk = 24;
    raw.dataset(name).gzip = 2;
    raw.dataset(name).shuffle = true;
  }
  const std::string input_path = dir.file("in.h5");
  testing::write_raw(input_path, raw);
  const std::string output_path = dir.file("out.h5");
  {
    const Hdf5Reader input(input_path);
    WriteOptions options;
    options.mode = WriteMode::repaired;
    options.command = "repair";
    options.quat_order = QuatOrder::xyzw;  // ignored: the input's order wins
    options.layout.chunk_frames = 1000;
    Hdf5Writer writer(output_path, input, options);
    write_all(writer, read_all(input), frame_stats(81), 24);
    writer.finish(summary_for(input.header()));
  }
  const Hdf5Reader output(output_path);
  EXPECT_EQ(output.quat_order(), QuatOrder::wxyz);
  EXPECT_EQ(output.layout().chunk_frames, 24);
  EXPECT_EQ(output.layout().gzip_level, 2);
  EXPECT_TRUE(output.layout().shuffle);
  expect_same_motion(read_all(output), data);
  const RawReader check(output_path);
  // nothing narrowed: the frames keep the input's float64 (tests/io/hdf5_float64_test.cpp has the values)
  EXPECT_EQ(check.type("/frames/local_rotation"), (std::pair<H5T_class_t, std::size_t>{H5T_FLOAT, 8}));
  EXPECT_EQ(check.type("/frames/root_translation"), (std::pair<H5T_class_t, std::size_t>{H5T_FLOAT, 8}));
  // the input's float64 skeleton is copied as it is
  EXPECT_EQ(check.type("/skeleton/local_translation"), (std::pair<H5T_class_t, std::size_t>{H5T_FLOAT, 8}));
}

// A root attribute the output cannot hold: 10,000 strings (160 kB of heap references) fit an input
// written in HDF5's 1.8 format (dense attribute storage), not a repaired file in the default format,
// whose object headers take at most 64 kB. The copy fails after H5Aread allocated every string: the
// error names the attribute, no temporary is left, and the strings are freed (the scope guard in
// io/hdf5_copy.cpp), which malloc's count of bytes in use shows.
TEST(Hdf5Writer, FailedAttributeCopyNamesTheAttributeAndLeaksNothing) {
  const engine::MotionData data = testing::random_motion(31, {8});
  TempDir dir;
  const std::string input_path = dir.file("in.h5");
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
  testing::write_raw(input_path, testing::motion_file(data, QuatOrder::xyzw), fapl);
  {
    const hid_t file = H5Fopen(input_path.c_str(), H5F_ACC_RDWR, fapl);
    ASSERT_GE(file, 0);
    std::vector<std::string> notes(10000);
    std::vector<const char*> pointers;
    for (std::size_t i = 0; i < notes.size(); ++i) {
      notes[i] = "note " + std::to_string(i);
      pointers.push_back(notes[i].c_str());
    }
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hsize_t n = notes.size();
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t attribute = H5Acreate2(file, "notes", type, space, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(attribute, 0);
    ASSERT_GE(H5Awrite(attribute, type, pointers.data()), 0);
    H5Aclose(attribute);
    H5Sclose(space);
    H5Tclose(type);
    H5Fclose(file);
  }
  H5Pclose(fapl);
  const Hdf5Reader input(input_path);
  const TempDir out;
  WriteOptions options;
  options.mode = WriteMode::repaired;
  auto attempt = [&] {
    try {
      Hdf5Writer writer(out.file("out.h5"), input, options);
      ADD_FAILURE() << "the attribute was copied: this test no longer provokes a failed copy";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("/ attribute notes: cannot create"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(out.entries().empty());
  };
  // bytes in use by malloc after libhdf5's free lists are returned (glibc; zero under ASan, whose
  // allocator does not count, and whose leak checker cannot see this leak: tools/lsan.supp suppresses
  // allocations made in H5T__conv_vlen)
  auto in_use = [] {
    H5garbage_collect();
    return static_cast<std::int64_t>(mallinfo2().uordblks);
  };
  attempt();  // first use: libhdf5 builds its type conversion paths
  const std::int64_t before = in_use();
  for (int i = 0; i < 3; ++i) attempt();
  const std::int64_t grown = in_use() - before;
  // leaking the strings would keep 3 x 10,000 malloc blocks of at least 32 bytes: 960 kB
  EXPECT_LT(grown, 200 * 1024) << "the strings read for the failed copy were not freed";
}

TEST(Hdf5Writer, DerivedFileCopiesUnknownObjectsAndAttributes) {
  const engine::MotionData data = testing::random_motion(24, {20});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.datasets.push_back(testing::raw_strings("/meta/notes", {"captured 2019", "marker set B"}));
  raw.datasets.push_back(testing::raw_numbers("/meta/calibration/gain", H5T_STD_I16LE, {2, 2}, {1, -2, 3, -4}));
  raw.datasets.push_back(testing::raw_numbers("/frames/contact", H5T_STD_U8LE, {20}, std::vector<double>(20, 1.0)));
  // an earlier run's statistics and provenance must be replaced, not merged
  raw.datasets.push_back(testing::raw_numbers("/stats/frames/stale", H5T_IEEE_F32LE, {20}, std::vector<double>(20, 9.0)));
  raw.datasets.push_back(testing::raw_strings("/masks/clean", {"old"}));
  raw.attributes.push_back(testing::string_attribute("/", "source", "AMASS/CMU"));
  raw.attributes.push_back(testing::number_attribute("/", "subject_count", H5T_STD_I32BE, 7));
  raw.attributes.push_back(testing::string_attribute("/skeleton", "up_axis", "Y"));
  raw.attributes.push_back(testing::string_attribute("/frames", "origin", "mocap"));
  raw.attributes.push_back(testing::string_attribute("/frames/local_rotation", "convention", "hamilton"));
  const std::string input_path = dir.file("in.h5");
  testing::write_raw(input_path, raw);
  const std::string output_path = dir.file("out.h5");
  {
    const Hdf5Reader input(input_path);
    WriteOptions options;
    options.mode = WriteMode::repaired;
    options.command = "repair";
    Hdf5Writer writer(output_path, input, options);
    write_all(writer, data, frame_stats(20), 20);
    writer.finish(summary_for(input.header()));
  }
  const RawReader out(output_path);
  EXPECT_EQ(out.strings("/meta/notes"), (std::vector<std::string>{"captured 2019", "marker set B"}));
  EXPECT_EQ(out.numbers("/meta/calibration/gain"), (std::vector<double>{1, -2, 3, -4}));
  EXPECT_EQ(out.numbers("/frames/contact"), std::vector<double>(20, 1.0));
  EXPECT_EQ(out.string_attribute("/", "source"), std::vector<std::string>{"AMASS/CMU"});
  EXPECT_EQ(out.number_attribute("/", "subject_count"), 7.0);
  EXPECT_EQ(out.string_attribute("/skeleton", "up_axis"), std::vector<std::string>{"Y"});
  EXPECT_EQ(out.string_attribute("/frames", "origin"), std::vector<std::string>{"mocap"});
  EXPECT_EQ(out.string_attribute("/frames/local_rotation", "convention"), std::vector<std::string>{"hamilton"});
  EXPECT_FALSE(out.exists("/stats/frames/stale"));
  EXPECT_TRUE(out.exists("/stats/frames/energy_before"));
  EXPECT_EQ(out.strings("/masks/clean"), std::vector<std::string>{"subject_0_walk"});
  // and it is still a valid motion file
  EXPECT_NO_THROW(Hdf5Reader{output_path});
}

// every object's creation and modification time, which must be zero (not tracked)
std::vector<std::pair<std::string, long long>> object_times(const std::string& path) {
  std::vector<std::pair<std::string, long long>> times;
  const RawReader raw(path);
  auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) noexcept -> herr_t {
    auto* out = static_cast<std::vector<std::pair<std::string, long long>>*>(data);
    out->emplace_back(name, static_cast<long long>(info->ctime + info->mtime + info->atime + info->btime));
    return 0;
  };
  EXPECT_GE(H5Ovisit(raw.file(), H5_INDEX_NAME, H5_ITER_INC, visit, &times), 0);
  return times;
}

TEST(Hdf5Writer, RewritingTheSameContentGivesIdenticalBytes) {
  const ScopedEpoch epoch("1700000000");
  const engine::MotionData data = testing::random_motion(25, {40, 25});
  TempDir dir;
  const std::string input_path = dir.file("in.h5");
  {
    Hdf5Writer writer(input_path, data.header, frames_options(QuatOrder::xyzw, 4, 16));
    write_all(writer, data, frame_stats(65), 16);
    writer.finish(engine::RunSummary{});
  }
  auto repair = [&](const std::string& name, std::int64_t block) {
    const Hdf5Reader input(input_path);
    WriteOptions options;
    options.mode = WriteMode::repaired;
    options.command = "repair";
    Hdf5Writer writer(dir.file(name), input, options);
    write_all(writer, data, frame_stats(65), block);
    writer.finish(summary_for(input.header()));
  };
  repair("a.h5", 7);   // blocks that end mid-chunk
  repair("b.h5", 32);
  const std::vector<char> a = testing::file_bytes(dir.file("a.h5"));
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == testing::file_bytes(dir.file("b.h5")));

  // and no object carries a time stamp that a later run would change; HDF5's defaults would add them,
  // as a file written with the raw API and default property lists shows
  const std::string defaults_path = dir.file("defaults.h5");
  testing::write_raw(defaults_path, testing::motion_file(data, QuatOrder::xyzw));
  const auto default_times = object_times(defaults_path);
  EXPECT_TRUE(std::any_of(default_times.begin(), default_times.end(), [](const auto& t) { return t.second != 0; }));
  for (const std::string& path : {input_path, dir.file("a.h5")}) {
    const auto times = object_times(path);
    EXPECT_GE(times.size(), 14u);
    for (const auto& [name, t] : times) EXPECT_EQ(t, 0) << path << ":/" << name;
  }
}

TEST(Hdf5Writer, DestroyingWithoutFinishRemovesTheTemporary) {
  const engine::MotionData data = testing::random_motion(26, {30});
  TempDir dir;
  {
    Hdf5Writer writer(dir.file("out.h5"), data.header, frames_options(QuatOrder::xyzw, -1, 8));
    engine::MemorySource source(data);
    engine::FrameBlock block;
    source.read(0, 16, block);
    const std::vector<engine::FrameStats> stats = frame_stats(16);
    writer.write(block, stats);
    const std::vector<std::string> during = dir.entries();
    ASSERT_EQ(during.size(), 1u);
    EXPECT_EQ(during[0].rfind("out.h5.tmp-", 0), 0u) << during[0];
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Hdf5Writer, FinishRenamesTheTemporaryIntoPlace) {
  const engine::MotionData data = testing::random_motion(27, {30});
  TempDir dir;
  const std::string path = dir.file("out.h5");
  Hdf5Writer writer(path, data.header, frames_options(QuatOrder::xyzw, -1, 8));
  write_all(writer, data, frame_stats(30), 30);
  EXPECT_FALSE(std::filesystem::exists(path));
  writer.finish(engine::RunSummary{});
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.h5"});
  EXPECT_NO_THROW(Hdf5Reader{path});
}

TEST(Hdf5Writer, WritesStatisticsMasksAndProvenance) {
  const ScopedEpoch epoch("86400");
  const engine::MotionData data = testing::random_motion(28, {10, 20, 5, 7});
  const std::vector<engine::FrameStats> stats = frame_stats(42);
  const engine::RunSummary summary = summary_for(data.header);
  TempDir dir;
  const std::string path = dir.file("out.h5");
  {
    WriteOptions options = frames_options(QuatOrder::xyzw, 1, 16);
    options.mode = WriteMode::repaired;
    options.command = "repair";
    options.input_name = "/data/corpora/walk.h5";
    Hdf5Writer writer(path, data.header, options);
    write_all(writer, data, stats, 16);
    writer.finish(summary);
  }
  const RawReader raw(path);
  auto column = [&](auto field) {
    std::vector<double> values;
    for (const engine::FrameStats& s : stats) values.push_back(static_cast<double>(field(s)));
    return values;
  };
  using S = const engine::FrameStats&;
  EXPECT_EQ(raw.numbers("/stats/frames/energy_before"), column([](S s) { return s.before.total; }));
  EXPECT_EQ(raw.numbers("/stats/frames/energy_after"), column([](S s) { return s.after.total; }));
  EXPECT_EQ(raw.numbers("/stats/frames/sphere_before"), column([](S s) { return s.before.sphere; }));
  EXPECT_EQ(raw.numbers("/stats/frames/capsule_before"), column([](S s) { return s.before.capsule; }));
  EXPECT_EQ(raw.numbers("/stats/frames/sphere_after"), column([](S s) { return s.after.sphere; }));
  EXPECT_EQ(raw.numbers("/stats/frames/capsule_after"), column([](S s) { return s.after.capsule; }));
  EXPECT_EQ(raw.numbers("/stats/frames/penetration_before"), column([](S s) { return s.before.penetration; }));
  EXPECT_EQ(raw.numbers("/stats/frames/penetration_after"), column([](S s) { return s.after.penetration; }));
  EXPECT_EQ(raw.numbers("/stats/frames/steps"), column([](S s) { return s.steps; }));
  EXPECT_EQ(raw.numbers("/stats/frames/status"), column([](S s) { return static_cast<int>(s.status); }));
  EXPECT_EQ(raw.type("/stats/frames/status"), (std::pair<H5T_class_t, std::size_t>{H5T_INTEGER, 1}));
  EXPECT_EQ(raw.type("/stats/frames/steps"), (std::pair<H5T_class_t, std::size_t>{H5T_INTEGER, 4}));
  EXPECT_EQ(raw.string_attribute("/stats/frames/status", "names"),
            (std::vector<std::string>{"clean", "repaired", "reduced", "unchanged", "invalid", "smoothed"}));

  EXPECT_EQ(raw.numbers("/stats/clips/frames"), (std::vector<double>{10, 20, 5, 7}));
  EXPECT_EQ(raw.numbers("/stats/clips/colliding_before"), (std::vector<double>{0, 3, 2, 0}));
  EXPECT_EQ(raw.numbers("/stats/clips/colliding_after"), (std::vector<double>{0, 0, 1, 0}));
  EXPECT_EQ(raw.numbers("/stats/clips/clean"), (std::vector<double>{10, 17, 3, 6}));
  EXPECT_EQ(raw.numbers("/stats/clips/reduced"), (std::vector<double>{0, 0, 1, 0}));
  EXPECT_EQ(raw.numbers("/stats/clips/invalid"), (std::vector<double>{0, 0, 0, 1}));
  EXPECT_EQ(raw.numbers("/stats/clips/smoothed"), (std::vector<double>{0, 0, 0, 0}));
  EXPECT_EQ(raw.numbers("/stats/clips/energy_before"), (std::vector<double>{1e-12, 0.125 + 1e-12, 0.25 + 1e-12, 0.375 + 1e-12}));
  EXPECT_EQ(raw.type("/stats/clips/energy_after"), (std::pair<H5T_class_t, std::size_t>{H5T_FLOAT, 8}));
  EXPECT_EQ(raw.numbers("/stats/clips/max_penetration_after")[3], static_cast<double>(0.003f));

  EXPECT_EQ(raw.strings("/stats/pairs/name"), (std::vector<std::string>{"L_Knee ~ R_Knee", "L_Hip-L_Knee ~ R_Hip-R_Knee"}));
  EXPECT_EQ(raw.strings("/stats/pairs/kind"), (std::vector<std::string>{"sphere", "capsule"}));
  EXPECT_EQ(raw.numbers("/stats/pairs/a"), (std::vector<double>{4, 4}));
  EXPECT_EQ(raw.numbers("/stats/pairs/frames_before"), (std::vector<double>{7, 9}));
  EXPECT_EQ(raw.numbers("/stats/pairs/frames_after"), (std::vector<double>{1, 0}));
  EXPECT_EQ(raw.strings("/stats/pairs/rest_excluded"), std::vector<std::string>{"L_Hip ~ R_Hip"});
  EXPECT_EQ(raw.number_attribute("/stats/pairs", "broadphase_tested"), 123456789012.0);
  EXPECT_EQ(raw.number_attribute("/stats/pairs", "broadphase_culled"), 42.0);

  EXPECT_EQ(raw.strings("/masks/clean"), std::vector<std::string>{"subject_0_walk"});
  EXPECT_EQ(raw.strings("/masks/repaired"), std::vector<std::string>{"subject_1_walk"});
  EXPECT_EQ(raw.strings("/masks/unresolved"), (std::vector<std::string>{"subject_2_walk", "subject_3_walk"}));

  EXPECT_EQ(raw.string_attribute("/provenance", "command"), std::vector<std::string>{"repair"});
  EXPECT_EQ(raw.string_attribute("/provenance", "method"), std::vector<std::string>{"seed"});
  EXPECT_EQ(raw.string_attribute("/provenance", "input_file"), std::vector<std::string>{"walk.h5"});
  EXPECT_EQ(raw.string_attribute("/provenance", "input_checksum"), std::vector<std::string>{"00c0ffee12345678"});
  EXPECT_EQ(raw.string_attribute("/provenance", "created"), std::vector<std::string>{"1970-01-02T00:00:00Z"});
  EXPECT_EQ(raw.string_attribute("/provenance", "engine_version").size(), 1u);
  EXPECT_EQ(raw.string_attribute("/provenance", "engine_commit").size(), 1u);
  EXPECT_EQ(raw.number_attribute("/provenance", "steps"), 77.0);
  EXPECT_EQ(raw.number_attribute("/provenance", "rho"), static_cast<double>(0.0375f));
  EXPECT_EQ(raw.number_attribute("/provenance", "renormalize"), 1.0);
  const engine::Params defaults;
  EXPECT_EQ(raw.number_attribute("/provenance", "lambda"), static_cast<double>(defaults.lambda));
  EXPECT_EQ(raw.number_attribute("/provenance", "exclude_depth"), defaults.exclude_depth);
  EXPECT_EQ(raw.number_attribute("/provenance", "step_size"), static_cast<double>(defaults.step_size));
  EXPECT_EQ(raw.number_attribute("/provenance", "tolerance"), static_cast<double>(defaults.tolerance));
  EXPECT_EQ(raw.number_attribute("/provenance", "exclude_rest_overlaps"), 0.0);
  EXPECT_EQ(raw.number_attribute("/provenance", "quat_norm_tolerance"), static_cast<double>(defaults.quat_norm_tolerance));
  EXPECT_EQ(raw.number_attribute("/provenance", "margin"), static_cast<double>(defaults.margin));
  EXPECT_EQ(raw.number_attribute("/provenance", "prior_weight"), static_cast<double>(defaults.prior_weight));
  EXPECT_EQ(raw.number_attribute("/provenance", "falloff_frames"), defaults.falloff_frames);
}

TEST(Hdf5Writer, StatsOnlyModeWritesStatisticsButNoFrames) {
  const engine::MotionData data = testing::random_motion(29, {12, 12, 12, 12});
  TempDir dir;
  const std::string path = dir.file("stats.h5");
  {
    WriteOptions options = frames_options(QuatOrder::xyzw, -1, 10);
    options.mode = WriteMode::stats_only;
    options.command = "check";
    Hdf5Writer writer(path, data.header, options);
    write_all(writer, data, frame_stats(48), 10);
    writer.finish(summary_for(data.header));
  }
  const RawReader raw(path);
  EXPECT_FALSE(raw.exists("/frames"));
  EXPECT_EQ(raw.strings("/skeleton/node_names"), data.header.skeleton.joint_name);
  EXPECT_EQ(raw.numbers("/stats/frames/steps").size(), 48u);
  EXPECT_EQ(raw.strings("/masks/repaired"), std::vector<std::string>{"subject_1_walk"});
  EXPECT_EQ(raw.string_attribute("/provenance", "command"), std::vector<std::string>{"check"});
}

TEST(Hdf5Writer, ReportsCannotCreateInAMissingFolder) {
  const engine::MotionData data = testing::random_motion(30, {3});
  TempDir dir;
  const std::string path = dir.file("no/such/folder/out.h5");
  try {
    Hdf5Writer writer(path, data.header, frames_options(QuatOrder::xyzw, -1, 8));
    ADD_FAILURE() << "created " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::cannot_create);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// A child process under a 256 KiB file size limit writes a larger file: the writer must report
// write_failed naming the file, and leave nothing behind.
TEST(Hdf5Writer, ReportsWriteFailedAtTheFileSizeLimit) {
  const engine::MotionData data = testing::random_motion(31, {4000});
  TempDir dir;
  const std::string path = dir.file("big.h5");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{256 * 1024, 256 * 1024};
    setrlimit(RLIMIT_FSIZE, &limit);
    int code = 1;
    try {
      Hdf5Writer writer(path, data.header, frames_options(QuatOrder::xyzw, -1, 256));
      write_all(writer, data, frame_stats(4000), 256);
      writer.finish(engine::RunSummary{});
      code = 2;  // a 1.5 MB file fitted under 256 KiB
    } catch (const Error& e) {
      code = e.kind() == ErrorKind::write_failed && std::string(e.what()).find(path) != std::string::npos ? 0 : 3;
      if (code != 0) std::fprintf(stderr, "%s\n", e.what());
    }
    std::_Exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: no exception, 2: write succeeded, 3: wrong kind or message";
  EXPECT_TRUE(dir.entries().empty());
}

}  // namespace
}  // namespace declash::io
