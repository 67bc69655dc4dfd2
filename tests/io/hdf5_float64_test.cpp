// Nothing narrowed: float64 /frames (numpy's default dtype, so most h5py files) stay float64 in a
// repaired file. Quaternions and root positions a run leaves as they were keep the input's own float64
// bits; the ones it changes get the run's float32 values, widened exactly. The input checksum hashes
// the file's own values, so float64 input hashes its float64 bytes. The engine works in float32, so the
// reference for "the run's values" is the same repair of a float32 file holding the narrowed numbers.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <random>

#include "datasets/generator.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/pipeline/run_summary.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"
#include "tests/io/hdf5_test_files.hpp"
#include "tests/io/repair_file.hpp"

namespace declash::io {
namespace {

using testing::RawFile;
using testing::RawReader;
using testing::TempDir;

class NullSink final : public engine::FrameSink {
 public:
  void write(const engine::FrameBlock&, std::span<const engine::FrameStats>) override {}
  void finish(const engine::RunSummary&) override {}
};

// A generated corpus (about a third of its frames colliding) as MotionData.
engine::MotionData generated_motion(std::int64_t frames, int clips) {
  datasets::GeneratorOptions options;
  options.frames = frames;
  options.clips = clips;
  options.seed = 11;
  options.colliding_fraction = 0.3;
  datasets::GeneratedSource source(options);
  engine::MotionData data;
  data.header = source.header();
  source.read(0, frames, data.frames);
  return data;
}

// The DESIGN layout of `data` as h5py writes it by default (contiguous float64 frames), every value
// moved off the float32 grid: quaternions perturbed by ~1e-7 and renormalised in double, translations
// shifted by ~1e-7 m, so that a float64 value survives only if nobody narrowed it.
RawFile full_precision_file(const engine::MotionData& data, QuatOrder order, std::uint64_t seed) {
  RawFile file = testing::motion_file(data, order, H5T_IEEE_F64LE);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> tiny(-3e-7, 3e-7);
  std::vector<double>& rotation = file.dataset("/frames/local_rotation").numbers;
  for (std::size_t i = 0; i < rotation.size(); i += 4) {
    double norm = 0.0;
    for (int c = 0; c < 4; ++c) {
      rotation[i + c] += tiny(rng);
      norm += rotation[i + c] * rotation[i + c];
    }
    for (int c = 0; c < 4; ++c) rotation[i + c] /= std::sqrt(norm);
  }
  for (double& t : file.dataset("/frames/root_translation").numbers) t += tiny(rng);
  return file;
}

// The same file with every frame value narrowed to float32 (what the engine sees of the float64 file).
RawFile narrowed_file(RawFile file) {
  for (const char* name : {"/frames/local_rotation", "/frames/root_translation"}) {
    testing::RawDataset& d = file.dataset(name);
    d.type = H5T_IEEE_F32LE;
    for (double& v : d.numbers) v = static_cast<double>(static_cast<float>(v));
  }
  return file;
}

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

engine::RunSummary repair(const std::string& input, const std::string& output, int threads = 2) {
  return testing::repair_file(input, output, engine::Params{}, threads, 64);
}

std::uint64_t checksum_of(const std::string& input) {
  Hdf5Reader reader(input);
  NullSink sink;
  engine::PipelineOptions pipeline;
  pipeline.threads = 2;
  pipeline.shard_frames = 64;
  return engine::run_pipeline(reader, sink, engine::Params{}, pipeline).input_checksum;
}

std::vector<std::uint8_t> statuses(const RawReader& file) {
  const std::vector<double> s = file.numbers("/stats/frames/status");
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

TEST(Hdf5Float64, RepairKeepsFloat64CleanFramesBitForBitAndChangedFramesAsRepaired) {
  const engine::MotionData data = generated_motion(480, 3);
  for (const QuatOrder order : {QuatOrder::xyzw, QuatOrder::wxyz}) {
    SCOPED_TRACE(quat_order_name(order));
    TempDir dir;
    RawFile wide = full_precision_file(data, order, 5);
    testing::write_raw(dir.file("wide.h5"), wide);
    testing::write_raw(dir.file("narrow.h5"), narrowed_file(wide));
    repair(dir.file("wide.h5"), dir.file("wide.out.h5"));
    repair(dir.file("narrow.h5"), dir.file("narrow.out.h5"));

    const RawReader out(dir.file("wide.out.h5"));
    const RawReader reference(dir.file("narrow.out.h5"));
    for (const char* name : {"/frames/local_rotation", "/frames/root_translation"})
      EXPECT_EQ(out.type(name), (std::pair<H5T_class_t, std::size_t>{H5T_FLOAT, 8})) << name << " was narrowed";
    // the engine saw the same float32 numbers both times
    const std::vector<std::uint8_t> status = statuses(out);
    ASSERT_EQ(status, statuses(reference));

    const std::vector<double>& input = wide.dataset("/frames/local_rotation").numbers;
    const std::vector<double> written = out.numbers("/frames/local_rotation");
    const std::vector<double> repaired = reference.numbers("/frames/local_rotation");
    ASSERT_EQ(written.size(), input.size());
    const std::size_t per_frame = 4 * static_cast<std::size_t>(data.header.num_joints());
    int clean = 0, changed_frames = 0;
    for (std::size_t f = 0; f < status.size(); ++f) {
      SCOPED_TRACE("frame " + std::to_string(f));
      bool frame_changed = false;
      for (std::size_t q = f * per_frame; q < (f + 1) * per_frame; q += 4) {
        bool moved = false;  // did the run change this quaternion (its float32 value)?
        for (int c = 0; c < 4; ++c) moved = moved || static_cast<float>(input[q + c]) != static_cast<float>(repaired[q + c]);
        for (int c = 0; c < 4; ++c) {
          const double expected = moved ? repaired[q + c] : input[q + c];
          ASSERT_EQ(bits(written[q + c]), bits(expected)) << "value " << q + c;
        }
        frame_changed = frame_changed || moved;
      }
      if (status[f] == static_cast<std::uint8_t>(engine::FrameStatus::clean)) {
        ++clean;
        EXPECT_FALSE(frame_changed) << "a clean frame moved";
      }
      changed_frames += frame_changed ? 1 : 0;
    }
    // representative: both kinds of frames are there, and the input really needs float64
    EXPECT_GT(clean, 100);
    EXPECT_GT(changed_frames, 50);
    int off_grid = 0;
    for (const double v : input) off_grid += static_cast<double>(static_cast<float>(v)) != v ? 1 : 0;
    EXPECT_GT(off_grid, static_cast<int>(input.size() * 9 / 10));

    // the root never moves: every root position is the input's float64, bit for bit
    const std::vector<double>& root_in = wide.dataset("/frames/root_translation").numbers;
    const std::vector<double> root_out = out.numbers("/frames/root_translation");
    ASSERT_EQ(root_out.size(), root_in.size());
    for (std::size_t i = 0; i < root_in.size(); ++i) ASSERT_EQ(bits(root_out[i]), bits(root_in[i])) << "value " << i;
  }
}

TEST(Hdf5Float64, ChecksumHashesTheFilesOwnValues) {
  const engine::MotionData data = generated_motion(200, 2);
  TempDir dir;
  // float32 and float64 files of the same (float32-exact) numbers
  testing::write_raw(dir.file("f32.h5"), testing::motion_file(data, QuatOrder::xyzw, H5T_IEEE_F32LE));
  testing::write_raw(dir.file("f64.h5"), testing::motion_file(data, QuatOrder::xyzw, H5T_IEEE_F64LE));
  // two float64 files that differ only below float32 precision: the engine sees the same numbers
  RawFile wide = full_precision_file(data, QuatOrder::xyzw, 1);
  RawFile other = wide;
  const std::size_t value = 4 * 24 * 150 + 7;
  double& changed = other.dataset("/frames/local_rotation").numbers[value];
  changed = std::nextafter(changed, 2.0);
  ASSERT_EQ(static_cast<float>(changed), static_cast<float>(wide.dataset("/frames/local_rotation").numbers[value]));
  testing::write_raw(dir.file("wide.h5"), wide);
  testing::write_raw(dir.file("wide_again.h5"), wide);
  testing::write_raw(dir.file("other.h5"), other);
  // the same float32 numbers stored chunked and compressed: deflate alone (read with pread and inflated
  // by io/deflate_chunks), and with a fletcher32 checksum (which declash leaves to libhdf5)
  RawFile gzip = testing::motion_file(data, QuatOrder::xyzw, H5T_IEEE_F32LE);
  for (const char* name : {"/frames/local_rotation", "/frames/root_translation"}) {
    gzip.dataset(name).chunk = 32;
    gzip.dataset(name).gzip = 4;
  }
  testing::write_raw(dir.file("gzip.h5"), gzip);
  for (const char* name : {"/frames/local_rotation", "/frames/root_translation"}) gzip.dataset(name).fletcher32 = true;
  testing::write_raw(dir.file("gzip_fletcher32.h5"), gzip);

  EXPECT_NE(checksum_of(dir.file("f32.h5")), checksum_of(dir.file("f64.h5")));
  EXPECT_NE(checksum_of(dir.file("wide.h5")), checksum_of(dir.file("other.h5")));
  EXPECT_EQ(checksum_of(dir.file("wide.h5")), checksum_of(dir.file("wide_again.h5")));
  EXPECT_EQ(checksum_of(dir.file("f32.h5")), checksum_of(dir.file("gzip.h5")));
  EXPECT_EQ(checksum_of(dir.file("f32.h5")), checksum_of(dir.file("gzip_fletcher32.h5")));
  EXPECT_TRUE(Hdf5Reader(dir.file("f32.h5")).reads_rotations_directly());
  EXPECT_TRUE(Hdf5Reader(dir.file("gzip.h5")).reads_rotations_directly());
  EXPECT_FALSE(Hdf5Reader(dir.file("gzip_fletcher32.h5")).reads_rotations_directly());
}

// The skeleton part of the checksum is the stored bytes too: float64 offsets that differ below float32
// precision (the engine gets the same float32 skeleton) give different checksums, equal files equal ones,
// and an int64 parent table differs from the int32 one of the same values.
TEST(Hdf5Float64, ChecksumHashesTheSkeletonsStoredBytes) {
  const engine::MotionData data = generated_motion(200, 2);
  TempDir dir;
  const RawFile wide = testing::motion_file(data, QuatOrder::xyzw, H5T_IEEE_F64LE);
  RawFile finer = wide;
  double& offset = finer.dataset("/skeleton/local_translation").numbers[3 * 2 + 1];
  const double before = offset;
  offset = std::nextafter(offset, 2.0);
  ASSERT_EQ(static_cast<float>(offset), static_cast<float>(before));
  RawFile wide_parents = wide;
  wide_parents.dataset("/skeleton/parent_indices").type = H5T_STD_I64LE;
  testing::write_raw(dir.file("wide.h5"), wide);
  testing::write_raw(dir.file("wide_again.h5"), wide);
  testing::write_raw(dir.file("finer.h5"), finer);
  testing::write_raw(dir.file("parents64.h5"), wide_parents);
  ASSERT_EQ(Hdf5Reader(dir.file("wide.h5")).header().skeleton.joint_offset,
            Hdf5Reader(dir.file("finer.h5")).header().skeleton.joint_offset);
  EXPECT_EQ(checksum_of(dir.file("wide.h5")), checksum_of(dir.file("wide_again.h5")));
  EXPECT_NE(checksum_of(dir.file("wide.h5")), checksum_of(dir.file("finer.h5")));
  EXPECT_NE(checksum_of(dir.file("wide.h5")), checksum_of(dir.file("parents64.h5")));
}

// A float64 frame the run does not change may hold a value float32 cannot (1e300, a denormal):
// it reaches the output as it was.
TEST(Hdf5Float64, ValuesFloat32CannotHoldSurviveUnchangedFrames) {
  engine::MotionData data = generated_motion(96, 1);
  RawFile file = testing::motion_file(data, QuatOrder::wxyz, H5T_IEEE_F64LE);
  std::vector<double>& q = file.dataset("/frames/local_rotation").numbers;
  const std::size_t frame = 40, per_frame = 4 * 24;
  q[frame * per_frame + 4 * 7 + 1] = 1e300;   // an invalid quaternion: passed through untouched
  q[frame * per_frame + 4 * 9 + 2] = 4.9e-324;  // the smallest float64 denormal
  TempDir dir;
  testing::write_raw(dir.file("odd.h5"), file);
  repair(dir.file("odd.h5"), dir.file("odd.out.h5"), 1);
  const RawReader out(dir.file("odd.out.h5"));
  EXPECT_EQ(statuses(out)[frame], static_cast<std::uint8_t>(engine::FrameStatus::invalid));
  const std::vector<double> written = out.numbers("/frames/local_rotation");
  for (std::size_t i = frame * per_frame; i < (frame + 1) * per_frame; ++i) EXPECT_EQ(bits(written[i]), bits(q[i])) << i;
}

}  // namespace
}  // namespace declash::io
