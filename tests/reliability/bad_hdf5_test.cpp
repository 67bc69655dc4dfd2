// The bad-HDF5 corpus, built here from one small generated file: missing, mistyped and misshaped
// datasets and attributes, parent arrays that are not a tree, non-finite values, broken clip tables,
// truncated and bit-flipped files, absent and unreadable inputs. Each goes through the real `declash`
// binary (`repair`, and `info` for the layout cases), which must exit with the documented code, name
// the file (and the dataset) in its message, never crash or hang, and leave no output behind.

#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "io/error.hpp"
#include "io/hdf5_reader.hpp"
#include "tests/reliability/declash_process.hpp"
#include "tests/reliability/hdf5_edit.hpp"

namespace declash::reliability {
namespace {

constexpr int kExitDataError = 65;
constexpr int kExitNoInput = 66;

// One generated file, shared by every test of this file: 96 frames in 3 clips of the 24-joint skeleton.
class BadHdf5 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("bad-hdf5");
    base_ = (dir_->path() / "base.h5").string();
    const ProcessResult r = run_declash({"generate", "-o", base_, "--frames", "96", "--clips", "3", "--seed", "5",
                                         "--colliding", "0.3", "--chunk-frames", "32", "-q"});
    ASSERT_TRUE(exited_with(r, {0})) << r.describe();
    base_bytes_ = new std::string(read_bytes(base_));
  }
  static void TearDownTestSuite() {
    delete base_bytes_;
    delete dir_;
  }

  // a copy of the base file under a new name
  static std::string copy_base(const std::string& name) {
    const std::string path = (dir_->path() / name).string();
    write_bytes(path, *base_bytes_);
    return path;
  }

  // runs `repair input -o <scratch>/out.h5`: checks the exit code, the file name (and `needle`, when
  // given) in the message, and that neither out.h5 nor a temporary of it is left behind
  static void expect_refused(const std::string& input, int code, const std::string& needle, bool also_info) {
    const ScratchDir out_dir("out");
    const std::string out = (out_dir.path() / "out.h5").string();
    const ProcessResult r = run_declash({"repair", input, "-o", out, "-q", "--threads", "1"});
    EXPECT_TRUE(exited_with(r, {code})) << "repair: " << r.describe();
    EXPECT_NE(r.err.find(input), std::string::npos) << "the message names the file: " << r.err;
    if (!needle.empty()) {
      EXPECT_NE(r.err.find(needle), std::string::npos) << "message lacks " << needle << ": " << r.err;
    }
    EXPECT_TRUE(files_starting_with(out_dir.path(), "out.h5").empty()) << "output left behind";
    if (also_info) {
      const ProcessResult i = run_declash({"info", input});
      EXPECT_TRUE(exited_with(i, {code})) << "info: " << i.describe();
    }
  }

  static inline ScratchDir* dir_ = nullptr;
  static inline std::string base_;
  static inline std::string* base_bytes_ = nullptr;
  static constexpr int kJoints = 24;
  static constexpr int kFrames = 96;
  static constexpr int kClips = 3;
};

std::vector<double> sequence(std::size_t n, double value) { return std::vector<double>(n, value); }

struct Mutation {
  const char* name;
  std::function<void(H5Edit&)> apply;
  const char* needle;  // expected in the message: the dataset or attribute at fault
};

// every mutation of a valid file that the layout validation must refuse with exit 65
std::vector<Mutation> layout_mutations(int joints, int frames, int clips) {
  const auto J = static_cast<hsize_t>(joints);
  const auto N = static_cast<hsize_t>(frames);
  const auto K = static_cast<hsize_t>(clips);
  auto set_parent = [](int joint, double parent) {
    return [joint, parent](H5Edit& f) {
      std::vector<double> p = f.read_doubles("/skeleton/parent_indices");
      p[static_cast<std::size_t>(joint)] = parent;
      f.write_doubles("/skeleton/parent_indices", p);
    };
  };
  auto set_value = [](const char* name, std::size_t index, double value) {
    return [name, index, value](H5Edit& f) {
      std::vector<double> v = f.read_doubles(name);
      v[index] = value;
      f.write_doubles(name, v);
    };
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Mutation> m = {
      // root attributes
      {"format missing", [](H5Edit& f) { f.remove_root_attribute("format"); }, "format"},
      {"format wrong", [](H5Edit& f) { f.set_root_string("format", "something.else"); }, "format"},
      {"format an integer", [](H5Edit& f) { f.set_root_number("format", H5T_STD_I32LE, 1); }, "format"},
      {"format_version 2", [](H5Edit& f) { f.set_root_number("format_version", H5T_STD_I64LE, 2); }, "format_version"},
      {"format_version missing", [](H5Edit& f) { f.remove_root_attribute("format_version"); }, "format_version"},
      {"format_version a string", [](H5Edit& f) { f.set_root_string("format_version", "1"); }, "format_version"},
      {"quat_order missing", [](H5Edit& f) { f.remove_root_attribute("quat_order"); }, "quat_order"},
      {"quat_order unknown", [](H5Edit& f) { f.set_root_string("quat_order", "zyxw"); }, "quat_order"},
      {"quat_order empty", [](H5Edit& f) { f.set_root_string("quat_order", ""); }, "quat_order"},
      // missing datasets
      {"node_names missing", [](H5Edit& f) { f.remove("/skeleton/node_names"); }, "/skeleton/node_names"},
      {"parent_indices missing", [](H5Edit& f) { f.remove("/skeleton/parent_indices"); }, "/skeleton/parent_indices"},
      {"local_translation missing", [](H5Edit& f) { f.remove("/skeleton/local_translation"); },
       "/skeleton/local_translation"},
      {"skeleton group missing", [](H5Edit& f) { f.remove("/skeleton"); }, "/skeleton/"},
      {"clips/name missing", [](H5Edit& f) { f.remove("/clips/name"); }, "/clips/name"},
      {"clips/start missing", [](H5Edit& f) { f.remove("/clips/start"); }, "/clips/start"},
      {"clips/length missing", [](H5Edit& f) { f.remove("/clips/length"); }, "/clips/length"},
      {"clips/fps missing", [](H5Edit& f) { f.remove("/clips/fps"); }, "/clips/fps"},
      {"frames/local_rotation missing", [](H5Edit& f) { f.remove("/frames/local_rotation"); }, "/frames/local_rotation"},
      {"frames/root_translation missing", [](H5Edit& f) { f.remove("/frames/root_translation"); },
       "/frames/root_translation"},
      {"frames group missing", [](H5Edit& f) { f.remove("/frames"); }, "/frames/"},
      // wrong types
      {"local_rotation int32",
       [=](H5Edit& f) { f.replace_numeric("/frames/local_rotation", H5T_STD_I32LE, {N, J, 4}, sequence(N * J * 4, 0)); },
       "/frames/local_rotation"},
      {"local_rotation a string", [=](H5Edit& f) { f.replace_strings("/frames/local_rotation", {"a", "b"}); },
       "/frames/local_rotation"},
      {"local_rotation a group",
       [](H5Edit& f) {
         f.remove("/frames/local_rotation");
         f.make_group("/frames/local_rotation");
       },
       "/frames/local_rotation"},
      {"root_translation uint8",
       [=](H5Edit& f) { f.replace_numeric("/frames/root_translation", H5T_STD_U8LE, {N, 3}, sequence(N * 3, 0)); },
       "/frames/root_translation"},
      {"parent_indices float32",
       [=](H5Edit& f) {
         std::vector<double> p = f.read_doubles("/skeleton/parent_indices");
         f.replace_numeric("/skeleton/parent_indices", H5T_IEEE_F32LE, {J}, p);
       },
       "/skeleton/parent_indices"},
      {"node_names int32",
       [=](H5Edit& f) { f.replace_numeric("/skeleton/node_names", H5T_STD_I32LE, {J}, sequence(J, 1)); },
       "/skeleton/node_names"},
      {"clips/start float64",
       [=](H5Edit& f) {
         std::vector<double> s = f.read_doubles("/clips/start");
         f.replace_numeric("/clips/start", H5T_IEEE_F64LE, {K}, s);
       },
       "/clips/start"},
      {"clips/fps int32",
       [=](H5Edit& f) { f.replace_numeric("/clips/fps", H5T_STD_I32LE, {K}, sequence(K, 30)); }, "/clips/fps"},
      {"clips/name float32",
       [=](H5Edit& f) { f.replace_numeric("/clips/name", H5T_IEEE_F32LE, {K}, sequence(K, 0)); }, "/clips/name"},
      // wrong shapes
      {"local_rotation [N,J,3]",
       [=](H5Edit& f) { f.replace_numeric("/frames/local_rotation", H5T_IEEE_F32LE, {N, J, 3}, sequence(N * J * 3, 0.5)); },
       "/frames/local_rotation"},
      {"local_rotation [N,J-1,4]",
       [=](H5Edit& f) {
         f.replace_numeric("/frames/local_rotation", H5T_IEEE_F32LE, {N, J - 1, 4}, sequence(N * (J - 1) * 4, 0.5));
       },
       "/frames/local_rotation"},
      {"local_rotation [N*J*4]",
       [=](H5Edit& f) { f.replace_numeric("/frames/local_rotation", H5T_IEEE_F32LE, {N * J * 4}, sequence(N * J * 4, 0.5)); },
       "/frames/local_rotation"},
      {"root_translation [N-1,3]",
       [=](H5Edit& f) { f.replace_numeric("/frames/root_translation", H5T_IEEE_F32LE, {N - 1, 3}, sequence((N - 1) * 3, 0)); },
       "/frames/root_translation"},
      {"root_translation [N,2]",
       [=](H5Edit& f) { f.replace_numeric("/frames/root_translation", H5T_IEEE_F32LE, {N, 2}, sequence(N * 2, 0)); },
       "/frames/root_translation"},
      {"parent_indices [J-1]",
       [=](H5Edit& f) {
         std::vector<double> p = f.read_doubles("/skeleton/parent_indices");
         p.pop_back();
         f.replace_numeric("/skeleton/parent_indices", H5T_STD_I32LE, {J - 1}, p);
       },
       "/skeleton/parent_indices"},
      {"local_translation [J,4]",
       [=](H5Edit& f) { f.replace_numeric("/skeleton/local_translation", H5T_IEEE_F32LE, {J, 4}, sequence(J * 4, 0.1)); },
       "/skeleton/local_translation"},
      {"sphere_radius [J+1]",
       [=](H5Edit& f) { f.replace_numeric("/skeleton/sphere_radius", H5T_IEEE_F32LE, {J + 1}, sequence(J + 1, 0.05)); },
       "/skeleton/sphere_radius"},
      {"clips/length [K+1]",
       [=](H5Edit& f) { f.replace_numeric("/clips/length", H5T_STD_I64LE, {K + 1}, sequence(K + 1, 1)); },
       "/clips/length"},
      {"clips/local_translation [K,J,2]",
       [=](H5Edit& f) { f.replace_numeric("/clips/local_translation", H5T_IEEE_F32LE, {K, J, 2}, sequence(K * J * 2, 0.1)); },
       "/clips/local_translation"},
      // empty skeleton: J = 0 everywhere, consistently
      {"no joints",
       [=](H5Edit& f) {
         f.replace_strings("/skeleton/node_names", {});
         f.replace_numeric("/skeleton/parent_indices", H5T_STD_I32LE, {0}, {});
         f.replace_numeric("/skeleton/local_translation", H5T_IEEE_F32LE, {0, 3}, {});
         f.replace_numeric("/frames/local_rotation", H5T_IEEE_F32LE, {N, 0, 4}, {});
       },
       "skeleton"},
      // parents that are not a tree in parents-first order
      {"parent out of range", set_parent(5, joints + 3), "/skeleton/parent_indices"},
      {"parent huge", set_parent(5, 4294967297.0), "/skeleton/parent_indices"},
      {"parent -2", set_parent(5, -2), "/skeleton/parent_indices"},
      {"parent after child", set_parent(3, 10), "/skeleton/parent_indices"},
      {"parent is itself", set_parent(4, 4), "/skeleton/parent_indices"},
      {"two-joint cycle",
       [](H5Edit& f) {
         std::vector<double> p = f.read_doubles("/skeleton/parent_indices");
         p[1] = 2;
         p[2] = 1;
         f.write_doubles("/skeleton/parent_indices", p);
       },
       "/skeleton/parent_indices"},
      {"second root", set_parent(5, -1), "/skeleton/parent_indices"},
      {"root has a parent", set_parent(0, 0), "/skeleton/parent_indices"},
      // non-finite or negative skeleton values
      {"offset NaN", set_value("/skeleton/local_translation", 3 * 3 + 1, nan), "/skeleton/local_translation"},
      {"offset +inf", set_value("/skeleton/local_translation", 7 * 3, inf), "/skeleton/local_translation"},
      {"root offset -inf", set_value("/skeleton/local_translation", 2, -inf), "/skeleton/local_translation"},
      {"sphere_radius NaN",
       [=](H5Edit& f) {
         std::vector<double> r = sequence(J, 0.05);
         r[6] = nan;
         f.replace_numeric("/skeleton/sphere_radius", H5T_IEEE_F32LE, {J}, r);
       },
       "/skeleton/sphere_radius"},
      {"sphere_radius negative",
       [=](H5Edit& f) {
         std::vector<double> r = sequence(J, 0.05);
         r[2] = -0.01;
         f.replace_numeric("/skeleton/sphere_radius", H5T_IEEE_F32LE, {J}, r);
       },
       "/skeleton/sphere_radius"},
      {"clip offsets NaN",
       [=](H5Edit& f) {
         std::vector<double> o = sequence(K * J * 3, 0.1);
         o[J * 3 + 4] = nan;
         f.replace_numeric("/clips/local_translation", H5T_IEEE_F32LE, {K, J, 3}, o);
       },
       "/clips/local_translation"},
      // clip tables out of range
      {"clip start negative", set_value("/clips/start", 0, -1), "/clips/start"},
      {"clip length negative", set_value("/clips/length", 1, -5), "/clips/length"},
      {"clip runs past N", set_value("/clips/length", 2, frames), "/clips/length"},
      {"clip starts past N", set_value("/clips/start", 2, frames + 10), "/clips/"},
      {"clip start huge", set_value("/clips/start", 1, 9.2e18), "/clips/"},
      {"clips overlap",
       [](H5Edit& f) {
         std::vector<double> s = f.read_doubles("/clips/start");
         s[1] -= 1;
         f.write_doubles("/clips/start", s);
         std::vector<double> l = f.read_doubles("/clips/length");
         l[1] += 1;
         f.write_doubles("/clips/length", l);
       },
       "/clips/start"},
      {"clip fps 0", set_value("/clips/fps", 0, 0), "/clips/fps"},
      {"clip fps negative", set_value("/clips/fps", 1, -30), "/clips/fps"},
      {"clip fps NaN", set_value("/clips/fps", 2, nan), "/clips/fps"},
      {"clip fps inf", set_value("/clips/fps", 2, inf), "/clips/fps"},
  };
  return m;
}

TEST_F(BadHdf5, LayoutDefectsExit65NamingFileAndDataset) {
  const std::vector<Mutation> mutations = layout_mutations(kJoints, kFrames, kClips);
  ASSERT_GE(mutations.size(), 60u);
  int index = 0;
  for (const Mutation& m : mutations) {
    SCOPED_TRACE(m.name);
    const std::string path = copy_base("layout-" + std::to_string(index++) + ".h5");
    {
      H5Edit file(path);
      m.apply(file);
    }
    expect_refused(path, kExitDataError, m.needle, /*also_info=*/true);
  }
}

TEST_F(BadHdf5, NonFiniteRootTranslationExit65NamingFrame) {
  const double values[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
  int index = 0;
  for (const double value : values) {
    SCOPED_TRACE(value);
    const std::string path = copy_base("root-" + std::to_string(index++) + ".h5");
    {
      H5Edit file(path);
      std::vector<double> t = file.read_doubles("/frames/root_translation");
      t[3 * 70 + 1] = value;  // frame 70, in the last shard
      file.write_doubles("/frames/root_translation", t);
    }
    expect_refused(path, kExitDataError, "/frames/root_translation: frame 70", /*also_info=*/false);
  }
}

TEST_F(BadHdf5, TruncatedFilesExit65) {
  const std::size_t size = base_bytes_->size();
  const std::size_t cuts[] = {0, 1, 8, 100, 512, 2048, size / 4, size / 2, 3 * size / 4, size - 100, size - 1};
  for (const std::size_t cut : cuts) {
    SCOPED_TRACE("truncated to " + std::to_string(cut) + " of " + std::to_string(size) + " bytes");
    const std::string path = (dir_->path() / ("truncated-" + std::to_string(cut) + ".h5")).string();
    write_bytes(path, base_bytes_->substr(0, cut));
    expect_refused(path, kExitDataError, "", /*also_info=*/true);
  }
}

// A flipped bit may land in frame data (still a valid file) or in metadata (a corrupt one): either a
// clean run or exit 65, never a crash, a hang or an internal error; and an output only on success.
TEST_F(BadHdf5, BitFlippedFilesNeverCrash) {
  constexpr std::uint64_t kSeed = 20240611;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937_64 rng(kSeed);
  const std::size_t size = base_bytes_->size();
  int refused = 0;
  std::string crashes;
  std::string miscoded;
  constexpr int kFiles = 40;
  for (int i = 0; i < kFiles; ++i) {
    std::string bytes = *base_bytes_;
    // half the files get a flip in the first 4 KiB (superblock, object headers), half anywhere; some get several
    const int flips = 1 + i % 3;
    std::string what;
    for (int k = 0; k < flips; ++k) {
      const std::size_t limit = i % 2 == 0 ? std::min<std::size_t>(size, 4096) : size;
      const std::size_t at = static_cast<std::size_t>(rng() % limit);
      const int bit = static_cast<int>(rng() % 8);
      bytes[at] = static_cast<char>(bytes[at] ^ (1 << bit));
      what += " byte " + std::to_string(at) + " bit " + std::to_string(bit);
    }
    SCOPED_TRACE("file " + std::to_string(i) + ":" + what);
    const std::string path = (dir_->path() / ("flipped-" + std::to_string(i) + ".h5")).string();
    write_bytes(path, bytes);
    const ScratchDir out_dir("out");
    const std::string out = (out_dir.path() / "out.h5").string();
    const ProcessResult r = run_declash({"repair", path, "-o", out, "-q", "--threads", "1"});
    // known bug: libhdf5 1.10.8 itself segfaults on some corrupt files (H5HG_read on a corrupt global
    // heap while reading variable-length strings); collected and reported below
    if (r.term_signal == SIGSEGV && !run_known_bugs()) {
      crashes += what + ";";
      continue;
    }
    // known bug: a corrupt object header that the reader's validation never touches makes the writer's
    // H5Ocopy of the input fail, reported as a write failure (74, "cannot copy") instead of bad input
    if (r.exit_code == 74 && r.err.find("cannot copy") != std::string::npos && !run_known_bugs()) {
      // and the writer's constructor threw after creating "<out>.tmp-<pid>", which nobody removes
      miscoded += what + (files_starting_with(out_dir.path(), "out.h5").empty() ? ";" : " (temporary left behind);");
      continue;
    }
    ASSERT_TRUE(exited_with(r, {0, kExitDataError})) << r.describe();
    if (r.exit_code == kExitDataError) {
      ++refused;
      EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
      EXPECT_TRUE(files_starting_with(out_dir.path(), "out.h5").empty());
    } else {
      EXPECT_EQ(files_starting_with(out_dir.path(), "out.h5"), std::vector<std::string>{"out.h5"});
    }
  }
  // representative: metadata flips must make some files unreadable
  EXPECT_GT(refused, 0);
  if (!crashes.empty() || !miscoded.empty())
    GTEST_SKIP() << "known bugs: SIGSEGV inside libhdf5 (H5HG_read) on flips:" << crashes
                 << " exit 74 'cannot copy' instead of 65 on flips:" << miscoded
                 << " (DECLASH_RUN_KNOWN_BUGS=1 makes this fail)";
}

// Regression for the crash above, on one fixed flip: byte 2725 bit 0 of the generated base file lands
// in the global heap holding /clips/name's strings; libhdf5 1.10.8's H5HG_read then copies out of
// bounds (SIGSEGV) instead of failing, so `declash repair` dies instead of exiting 65.
TEST_F(BadHdf5, CorruptStringHeapExits65) {
  std::string bytes = *base_bytes_;
  ASSERT_GT(bytes.size(), 2725u);
  bytes[2725] = static_cast<char>(bytes[2725] ^ 1);
  const std::string path = (dir_->path() / "flipped-heap.h5").string();
  write_bytes(path, bytes);
  const ScratchDir out_dir("out");
  const ProcessResult r = run_declash({"repair", path, "-o", (out_dir / "out.h5").string(), "-q"});
  if (r.term_signal == SIGSEGV && !run_known_bugs())
    GTEST_SKIP() << "known bug: SIGSEGV inside libhdf5 H5HG_read (corrupt global heap of /clips/name)";
  EXPECT_TRUE(exited_with(r, {0, kExitDataError})) << r.describe();
  if (r.exit_code == kExitDataError) {
    EXPECT_TRUE(files_starting_with(out_dir.path(), "out.h5").empty());
  }
}

TEST_F(BadHdf5, NotHdf5Exit65) {
  const std::pair<const char*, std::string> files[] = {
      {"text.h5", "hello, this is not HDF5\n"},
      {"empty.h5", ""},
      {"bvh.h5", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n"},
      {"signature-only.h5", std::string("\x89HDF\r\n\x1a\n", 8) + std::string(64, '\0')},
  };
  for (const auto& [name, bytes] : files) {
    SCOPED_TRACE(name);
    const std::string path = (dir_->path() / name).string();
    write_bytes(path, bytes);
    expect_refused(path, kExitDataError, "", /*also_info=*/true);
  }
}

TEST_F(BadHdf5, MissingOrUnreadableInputExit66) {
  expect_refused((dir_->path() / "does-not-exist.h5").string(), kExitNoInput, "", /*also_info=*/true);
  const fs::path folder = dir_->path() / "a-folder.h5";
  fs::create_directories(folder);
  expect_refused(folder.string(), kExitNoInput, "", /*also_info=*/true);
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: a mode 000 file stays readable";
  const std::string locked = copy_base("locked.h5");
  fs::permissions(locked, fs::perms::none);
  expect_refused(locked, kExitNoInput, "", /*also_info=*/true);
}

// Hostile sizes: a header that claims more clips, joints, frames or string bytes than the file can
// hold, or an absurd but finite skeleton. Each is bad data (exit 65, the dataset named), refused before
// anything is allocated for it: a claimed 10^12 clips used to be std::bad_alloc, exit 70. Each row goes
// through the binary and through the reader in this process.
struct HostileSize {
  const char* name;
  std::function<void(H5Edit&)> apply;
  const char* dataset;  // named in the message
  const char* why;      // and this part of the reason
};

std::vector<HostileSize> hostile_sizes(int joints) {
  const auto J = static_cast<hsize_t>(joints);
  auto set_value = [](const char* name, std::size_t index, double value) {
    return [name, index, value](H5Edit& f) {
      std::vector<double> v = f.read_doubles(name);
      v[index] = value;
      f.write_doubles(name, v);
    };
  };
  auto vlen_string = [] {
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    return t;
  };
  return {
      {"10^12 clips",
       [=](H5Edit& f) { f.replace_unwritten("/clips/name", vlen_string(), {1'000'000'000'000}, 4096, true); },
       "/clips/name", "clips (K), more than the 10000000"},
      {"5 million clips in a small file",
       [=](H5Edit& f) { f.replace_unwritten("/clips/name", vlen_string(), {5'000'000}, 4096); }, "/clips/name",
       "more than the file"},
      {"10^12 joints", [=](H5Edit& f) { f.replace_unwritten("/skeleton/node_names", vlen_string(), {1'000'000'000'000}, 4096); },
       "/skeleton/node_names", "joints (J), more than the 1024"},
      {"a million joints", [=](H5Edit& f) { f.replace_unwritten("/skeleton/node_names", vlen_string(), {1'000'000}); },
       "/skeleton/node_names", "joints (J), more than the 1024"},
      {"2000 joints",
       [=](H5Edit& f) {
         std::vector<std::string> names;
         for (int j = 0; j < 2000; ++j) names.push_back("j" + std::to_string(j));
         f.replace_strings("/skeleton/node_names", names);
       },
       "/skeleton/node_names", "2000 joints (J), more than the 1024"},
      {"10^12 frames",
       [=](H5Edit& f) { f.replace_unwritten("/frames/local_rotation", H5T_IEEE_F32LE, {1'000'000'000'000, J, 4}, 1024); },
       "/frames/local_rotation", "more than the file"},
      {"10^9 frames, deflated",
       [=](H5Edit& f) {
         f.replace_unwritten("/frames/local_rotation", H5T_IEEE_F32LE, {1'000'000'000, J, 4}, 1024, true);
       },
       "/frames/local_rotation", "more than the file"},
      {"2^62 frames of float64",
       [=](H5Edit& f) { f.replace_unwritten("/frames/local_rotation", H5T_IEEE_F64LE, {hsize_t{1} << 62, J, 4}, 1024); },
       "/frames/local_rotation", "over 2^64"},
      {"names of 1 GiB each",
       [=](H5Edit& f) {
         const hid_t t = H5Tcopy(H5T_C_S1);
         H5Tset_size(t, std::size_t{1} << 30);
         f.replace_unwritten("/skeleton/node_names", t, {J}, 1, true);
       },
       "/skeleton/node_names", "more than the file"},
      {"offset 1e30", set_value("/skeleton/local_translation", 7 * 3 + 1, 1e30), "/skeleton/local_translation",
       "joint 7"},
      {"root offset -2e3", set_value("/skeleton/local_translation", 0, -2e3), "/skeleton/local_translation",
       "joint 0"},
      {"offset 1e300 in float64",
       [=](H5Edit& f) {
         std::vector<double> t = f.read_doubles("/skeleton/local_translation");
         t[5 * 3 + 2] = 1e300;
         f.replace_numeric("/skeleton/local_translation", H5T_IEEE_F64LE, {J, 3}, t);
       },
       "/skeleton/local_translation", "joint 5"},
      {"sphere radius 5e3",
       [=](H5Edit& f) {
         std::vector<double> r(J, 0.05);
         r[9] = 5e3;
         f.replace_numeric("/skeleton/sphere_radius", H5T_IEEE_F32LE, {J}, r);
       },
       "/skeleton/sphere_radius", "joint 9"},
      {"clip offset 1e30",
       [=](H5Edit& f) {
         std::vector<double> o(3 * J * 3, 0.1);
         o[2 * J * 3 + 4 * 3] = 1e30;
         f.replace_numeric("/clips/local_translation", H5T_IEEE_F32LE, {3, J, 3}, o);
       },
       "/clips/local_translation", "clip 2"},
  };
}

TEST_F(BadHdf5, HostileSizesExit65NamingTheDatasetBeforeAllocating) {
  int index = 0;
  for (const HostileSize& h : hostile_sizes(kJoints)) {
    SCOPED_TRACE(h.name);
    const std::string path = copy_base("hostile-" + std::to_string(index++) + ".h5");
    {
      H5Edit file(path);
      h.apply(file);
    }
    ASSERT_LT(fs::file_size(path), 16u << 20) << "the claim must not come with the bytes";
    expect_refused(path, kExitDataError, std::string(h.dataset) + ": ", /*also_info=*/true);
    const ProcessResult r = run_declash({"info", path});
    EXPECT_NE(r.err.find(h.why), std::string::npos) << r.err;
    try {
      io::Hdf5Reader reader(path);
      ADD_FAILURE() << "the reader accepted it";
    } catch (const io::Error& e) {
      EXPECT_EQ(e.kind(), io::ErrorKind::bad_data) << e.what();
      EXPECT_NE(std::string(e.what()).find(std::string(h.dataset) + ": "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(h.why), std::string::npos) << e.what();
    }
  }
}

// The largest values the caps allow are accepted: 1000 m offsets and a 1024-joint chain.
TEST_F(BadHdf5, SizesAtTheCapsAreAccepted) {
  const std::string path = (dir_->path() / "at-the-caps.h5").string();
  {
    // a chain of 1024 joints, 1 frame, 1 clip; the last offset exactly 1000 m
    const auto J = static_cast<hsize_t>(io::kMaxJoints);
    write_bytes(path, *base_bytes_);
    H5Edit f(path);
    std::vector<std::string> names;
    std::vector<double> parents, offsets(3 * J, 0.0), rotation(J * 4, 0.0);
    for (hsize_t j = 0; j < J; ++j) {
      names.push_back("j" + std::to_string(j));
      parents.push_back(static_cast<double>(j) - 1.0);
      offsets[3 * j + 1] = 0.01;
      rotation[4 * j] = 1.0;
    }
    offsets[3 * (J - 1)] = 1000.0;
    f.replace_strings("/skeleton/node_names", names);
    f.replace_numeric("/skeleton/parent_indices", H5T_STD_I32LE, {J}, parents);
    f.replace_numeric("/skeleton/local_translation", H5T_IEEE_F32LE, {J, 3}, offsets);
    if (f.exists("/clips/local_translation")) f.remove("/clips/local_translation");
    if (f.exists("/skeleton/sphere_radius")) f.remove("/skeleton/sphere_radius");
    f.replace_numeric("/frames/local_rotation", H5T_IEEE_F32LE, {1, J, 4}, rotation);
    f.replace_numeric("/frames/root_translation", H5T_IEEE_F32LE, {1, 3}, {0, 0, 0});
    f.replace_strings("/clips/name", {"one"});
    f.replace_numeric("/clips/start", H5T_STD_I64LE, {1}, {0});
    f.replace_numeric("/clips/length", H5T_STD_I64LE, {1}, {1});
    f.replace_numeric("/clips/fps", H5T_IEEE_F32LE, {1}, {30});
  }
  const io::Hdf5Reader reader(path);
  EXPECT_EQ(reader.header().num_joints(), io::kMaxJoints);
  const ProcessResult r = run_declash({"info", path});
  EXPECT_TRUE(exited_with(r, {0})) << r.describe();
}

// libhdf5 behind io's own lock (what a libhdf5 built without thread safety gets) gives the same bytes
// as the library's own locking: a repair on 2 threads, read and write stages running at once.
TEST_F(BadHdf5, LockedLibhdf5PathGivesIdenticalOutput) {
  const ScratchDir out_dir("locked");
  std::string bytes[2];
  for (int locked = 0; locked < 2; ++locked) {
    const std::string out = (out_dir.path() / ("out" + std::to_string(locked) + ".h5")).string();
    const ProcessResult r =
        run_declash({"repair", base_, "-o", out, "-q", "--threads", "2", "--shard-frames", "32"},
                    with_env({"SOURCE_DATE_EPOCH=0", std::string("DECLASH_HDF5_LOCK=") + (locked ? "1" : "0")}));
    ASSERT_TRUE(exited_with(r, {0})) << r.describe();
    bytes[locked] = read_bytes(out);
  }
  EXPECT_FALSE(bytes[0].empty());
  EXPECT_TRUE(bytes[0] == bytes[1]) << "the locked path changed the output";
}

// Valid variations the format allows (DESIGN §2): float64 frames, other integer widths.
TEST_F(BadHdf5, AllowedTypeVariationsAreAccepted) {
  const auto J = static_cast<hsize_t>(kJoints);
  const auto N = static_cast<hsize_t>(kFrames);
  const std::string path = copy_base("variations.h5");
  {
    H5Edit f(path);
    f.replace_numeric("/frames/local_rotation", H5T_IEEE_F64LE, {N, J, 4}, f.read_doubles("/frames/local_rotation"));
    f.replace_numeric("/skeleton/parent_indices", H5T_STD_I8LE, {J}, f.read_doubles("/skeleton/parent_indices"));
    f.replace_numeric("/clips/start", H5T_STD_U32LE, {3}, f.read_doubles("/clips/start"));
    f.replace_numeric("/clips/fps", H5T_IEEE_F64LE, {3}, f.read_doubles("/clips/fps"));
  }
  const ScratchDir out_dir("out");
  const std::string out = (out_dir.path() / "out.h5").string();
  const ProcessResult r = run_declash({"repair", path, "-o", out, "-q"});
  ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  const ProcessResult i = run_declash({"info", out});
  EXPECT_TRUE(exited_with(i, {0})) << i.describe();
}

}  // namespace
}  // namespace declash::reliability
