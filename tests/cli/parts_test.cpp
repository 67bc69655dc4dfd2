// Split runs end to end (`--part K/N`, `--part auto`, `declash merge`): for N = 1, 2, 3 and 7 parts and
// both methods the merge is byte-identical to the run on one machine (and its JSON equal but for
// timings); bad part sets are refused with nothing written; a part killed mid-run leaves no part file
// and rerunning it alone completes the set; the examples in examples/cluster run here with the
// scheduler's variables set by hand.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/quat_order.hpp"
#include "tests/io/hdf5_test_files.hpp"
#include "tests/support/process.hpp"

namespace declash {
namespace {

using test::ProcessResult;
using test::read_bytes;
using test::run_declash;
using test::run_process;
using test::ScratchDir;
using test::with_env;
namespace fs = std::filesystem;

const std::string kEpoch = "SOURCE_DATE_EPOCH=1700000000";

ProcessResult declash(const std::vector<std::string>& args, std::vector<std::string> env = {}) {
  env.push_back(kEpoch);
  return run_declash(args, with_env(env));
}

// the JSON summary without what depends on the machine or the paths: timings, threads, file names
std::string comparable_json(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    bool skip = false;
    for (const char* key : {"\"seconds\"", "\"frames_per_second\"", "\"threads\"", "\"input\"", "\"output\""})
      skip = skip || line.find(key) != std::string::npos;
    if (!skip) out += line + "\n";
  }
  return out;
}

// 20,000 frames in 11 clips (3 of the whole run's 8192-frame shards), a third colliding
class Parts : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("parts");
    const ProcessResult r = declash({"generate", "-o", input(), "--frames", "20000", "--clips", "11", "--seed", "5",
                                     "--colliding", "0.33", "--chunk-frames", "256", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string input() { return dir_->file("in.h5"); }
  static std::string path(const std::string& name) { return dir_->file(name); }

  // the parts of one split: `command` is "repair" or "check"; returns the part files, last first
  static std::vector<std::string> make_parts(const std::string& command, int n, const std::string& tag,
                                             const std::vector<std::string>& flags) {
    std::vector<std::string> parts;
    for (int k = n; k >= 1; --k) {
      const std::string part = path(tag + "_part" + std::to_string(k) + "of" + std::to_string(n) + ".h5");
      std::vector<std::string> args{command, input(), command == "repair" ? "-o" : "--frames-out", part, "--part",
                                    std::to_string(k) + "/" + std::to_string(n), "-q", "--force"};
      args.insert(args.end(), flags.begin(), flags.end());
      const ProcessResult r = declash(args);
      EXPECT_EQ(r.exit_code, 0) << r.describe();
      parts.push_back(part);
    }
    return parts;
  }
  static ScratchDir* dir_;
};
ScratchDir* Parts::dir_ = nullptr;

TEST_F(Parts, MergeOfAnySplitIsByteIdenticalToTheOneMachineRun) {
  for (const std::string method : {"seed", "separate"}) {
    SCOPED_TRACE(method);
    const std::string whole = path("whole_" + method + ".h5");
    ASSERT_EQ(declash({"repair", input(), "-o", whole, "--method", method, "-q", "--json", whole + ".json"}).exit_code, 0);
    const std::string expected = read_bytes(whole);
    for (const int n : {1, 2, 3, 7}) {
      SCOPED_TRACE("parts " + std::to_string(n));
      std::vector<std::string> args{"merge"};
      for (const std::string& part : make_parts("repair", n, method, {"--method", method})) args.push_back(part);
      const std::string merged = path("merged_" + method + std::to_string(n) + ".h5");
      args.insert(args.end(), {"-o", merged, "-q", "--json", merged + ".json"});
      const ProcessResult r = declash(args);
      ASSERT_EQ(r.exit_code, 0) << r.describe();
      EXPECT_TRUE(read_bytes(merged) == expected) << merged << " differs from " << whole;
      EXPECT_EQ(comparable_json(read_bytes(merged + ".json")), comparable_json(read_bytes(whole + ".json")));
    }
  }
}

TEST_F(Parts, MergeOfCheckPartsEqualsCheckFramesOut) {
  const std::string whole = path("check_whole.h5");
  ASSERT_EQ(declash({"check", input(), "--frames-out", whole, "-q", "--json", whole + ".json"}).exit_code, 0);
  for (const int n : {2, 7}) {
    SCOPED_TRACE("parts " + std::to_string(n));
    std::vector<std::string> args{"merge"};
    for (const std::string& part : make_parts("check", n, "check", {})) args.push_back(part);
    const std::string merged = path("check_merged" + std::to_string(n) + ".h5");
    args.insert(args.end(), {"-o", merged, "-q", "--json", merged + ".json"});
    const ProcessResult r = declash(args);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_TRUE(read_bytes(merged) == read_bytes(whole)) << merged << " differs from " << whole;
    EXPECT_EQ(comparable_json(read_bytes(merged + ".json")), comparable_json(read_bytes(whole + ".json")));
  }
}

// float64 frames: a part keeps the input's own float64 values where it changed nothing, and merge
// rereads them from the part that holds them (a colliding random corpus, digits past float32's)
TEST_F(Parts, Float64InputMergesToTheSameBytes) {
  const std::string in = path("in64.h5");
  io::testing::RawFile raw = io::testing::motion_file(io::testing::random_motion(9, {700, 300, 900, 500, 600}),
                                                io::QuatOrder::xyzw, H5T_IEEE_F64LE);
  for (double& v : raw.dataset("/frames/root_translation").numbers) v += 1e-12;
  io::testing::write_raw(in, raw);
  const std::string whole = path("whole64.h5");
  ASSERT_EQ(declash({"repair", in, "-o", whole, "--method", "seed", "-q"}).exit_code, 0);
  std::vector<std::string> args{"merge"};
  for (int k = 1; k <= 3; ++k) {
    const std::string part = path("part64_" + std::to_string(k) + ".h5");
    const ProcessResult r = declash({"repair", in, "-o", part, "--part", std::to_string(k) + "/3", "--method", "seed", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    args.push_back(part);
  }
  args.insert(args.end(), {"-o", path("merged64.h5"), "-q"});
  const ProcessResult r = declash(args);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(read_bytes(path("merged64.h5")) == read_bytes(whole));
}

// a refused set: exit 65, the message names what is wrong, and no output (nor a temporary) is left
void expect_refused(const std::vector<std::string>& parts, const std::string& out, const std::string& says) {
  std::vector<std::string> args{"merge"};
  args.insert(args.end(), parts.begin(), parts.end());
  args.insert(args.end(), {"-o", out});
  const ProcessResult r = declash(args);
  EXPECT_EQ(r.exit_code, 65) << r.describe();
  EXPECT_NE(r.err.find(says), std::string::npos) << "expected \"" << says << "\" in:\n" << r.err;
  EXPECT_TRUE(test::files_starting_with(fs::path(out).parent_path(), fs::path(out).filename().string()).empty());
}

TEST_F(Parts, BadPartSetsAreRefusedNamingTheFilesAndNothingIsWritten) {
  const std::vector<std::string> three = make_parts("repair", 3, "bad", {"--method", "seed"});  // 3/3, 2/3, 1/3
  const std::string out = path("bad_merged.h5");
  // missing: part 2 of 3
  expect_refused({three[0], three[2]}, out, "part 2 missing");
  // duplicated: part 1 twice, under two names
  fs::copy_file(three[2], path("bad_copy_of_1.h5"), fs::copy_options::overwrite_existing);
  expect_refused({three[2], path("bad_copy_of_1.h5"), three[1], three[0]}, out, "are both part 1/3");
  expect_refused({three[2], path("bad_copy_of_1.h5"), three[1], three[0]}, out, "bad_copy_of_1.h5");
  // a part of another split (2 parts): overlapping ranges, named as different splits
  const std::vector<std::string> two = make_parts("repair", 2, "bad", {"--method", "seed"});
  expect_refused({two[1], three[1], three[0]}, out, "parts of different splits");
  // different parameters
  const std::vector<std::string> steps = make_parts("repair", 3, "steps", {"--method", "seed", "--steps", "60"});
  expect_refused({three[2], steps[1], three[0]}, out, "steps = 120");
  // a different input (another seed, same size and clip count)
  const std::string other = path("other.h5");
  ASSERT_EQ(declash({"generate", "-o", other, "--frames", "20000", "--clips", "11", "--seed", "6", "--colliding", "0.33",
                     "--chunk-frames", "256", "-q"}).exit_code, 0);
  const ProcessResult r = declash({"repair", other, "-o", path("other_part2.h5"), "--part", "2/3", "--method", "seed", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  expect_refused({three[2], path("other_part2.h5"), three[0]}, out, "parts of different inputs");
  // a file that is not a part
  expect_refused({input()}, out, "not a part file");
}

TEST_F(Parts, PartOptionIsCheckedAndAutoReadsTheScheduler) {
  for (const char* bad : {"0/3", "4/3", "2", "x/3", "1/0", "auto/x"}) {
    const ProcessResult r = declash({"repair", input(), "-o", path("never.h5"), "--part", bad, "-q"});
    EXPECT_EQ(r.exit_code, 64) << bad << ": " << r.describe();
    EXPECT_NE(r.err.find("--part"), std::string::npos) << r.err;
  }
  // more parts than clips
  EXPECT_EQ(declash({"repair", input(), "-o", path("never.h5"), "--part", "1/12", "-q"}).exit_code, 64);
  // auto with no scheduler
  const ProcessResult none = declash({"repair", input(), "-o", path("never.h5"), "--part", "auto", "-q"},
                                     {"SLURM_ARRAY_TASK_ID=", "JOB_COMPLETION_INDEX="});
  EXPECT_EQ(none.exit_code, 64);
  EXPECT_NE(none.err.find("SLURM_ARRAY_TASK_ID"), std::string::npos) << none.err;
  EXPECT_FALSE(fs::exists(path("never.h5")));

  // the same bytes as the explicit part: Slurm by count, Slurm by min/max (ids from 4), Kubernetes
  const std::string explicit_part = path("explicit_2of3.h5");
  ASSERT_EQ(declash({"repair", input(), "-o", explicit_part, "--part", "2/3", "--method", "seed", "-q"}).exit_code, 0);
  const struct {
    std::string name, part;
    std::vector<std::string> env;
  } cases[] = {
      {"slurm_count", "auto", {"SLURM_ARRAY_TASK_ID=1", "SLURM_ARRAY_TASK_COUNT=3", "SLURM_ARRAY_TASK_MIN=0"}},
      {"slurm_minmax", "auto", {"SLURM_ARRAY_TASK_ID=5", "SLURM_ARRAY_TASK_MIN=4", "SLURM_ARRAY_TASK_MAX=6"}},
      {"k8s", "auto/3", {"JOB_COMPLETION_INDEX=1"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string out = path("auto_" + c.name + ".h5");
    const ProcessResult r = declash({"repair", input(), "-o", out, "--part", c.part, "--method", "seed", "-q"}, c.env);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_TRUE(read_bytes(out) == read_bytes(explicit_part));
  }
  // a count that disagrees with the array's
  EXPECT_EQ(declash({"repair", input(), "-o", path("never.h5"), "--part", "auto/4", "-q"},
                    {"SLURM_ARRAY_TASK_ID=1", "SLURM_ARRAY_TASK_COUNT=3"}).exit_code, 64);
  // Kubernetes gives no count
  EXPECT_EQ(declash({"repair", input(), "-o", path("never.h5"), "--part", "auto", "-q"},
                    {"SLURM_ARRAY_TASK_ID=", "JOB_COMPLETION_INDEX=1"}).exit_code, 64);
}

TEST_F(Parts, KilledPartLeavesNoFileAndRerunningItCompletesTheSet) {
  const std::string whole = path("kill_whole.h5");
  ASSERT_EQ(declash({"repair", input(), "-o", whole, "--method", "seed", "-q"}).exit_code, 0);
  std::vector<std::string> parts = make_parts("repair", 3, "kill", {"--method", "seed"});
  const std::string second = parts[1];
  fs::remove(second);
  // part 2 of 3 covers the middle of the file: crash in the shard that holds frame 10,000
  const ProcessResult killed = declash({"repair", input(), "-o", second, "--part", "2/3", "--method", "seed", "-q"},
                                       {"DECLASH_FAULT_INJECT=segv-in-shard:10000"});
  EXPECT_NE(killed.exit_code, 0) << killed.describe();
  EXPECT_FALSE(fs::exists(second)) << "a killed part left a file under its final name";
  std::vector<std::string> args{"merge", parts[0], parts[2], "-o", path("kill_merged.h5")};
  EXPECT_EQ(declash(args).exit_code, 65) << "a set with a part missing must not merge";
  ASSERT_EQ(declash({"repair", input(), "-o", second, "--part", "2/3", "--method", "seed", "-q"}).exit_code, 0);
  args = {"merge", parts[0], parts[1], parts[2], "-o", path("kill_merged.h5"), "-q"};
  ASSERT_EQ(declash(args).exit_code, 0);
  EXPECT_TRUE(read_bytes(path("kill_merged.h5")) == read_bytes(whole));
}

// the lines between "# --- script begin" and "# --- script end" of a file, dedented
std::string script_between_markers(const std::string& file) {
  std::istringstream in(read_bytes(file));
  std::string line, out;
  bool inside = false;
  std::size_t indent = 0;
  while (std::getline(in, line)) {
    if (line.find("# --- script begin") != std::string::npos) {
      inside = true;
      indent = line.find('#');
      continue;
    }
    if (line.find("# --- script end") != std::string::npos) break;
    if (inside) out += (line.size() > indent ? line.substr(indent) : std::string()) + "\n";
  }
  return out;
}

std::vector<std::string> with_declash_on_path(std::vector<std::string> env) {
  const char* path = std::getenv("PATH");
  env.push_back("PATH=" + fs::path(DECLASH_EXE).parent_path().string() + ":" + (path ? path : "/usr/bin:/bin"));
  env.push_back(kEpoch);
  return env;
}

TEST_F(Parts, SlurmArrayExampleEndsWithTheMerge) {
  const std::string script = std::string(DECLASH_SOURCE_DIR) + "/examples/cluster/slurm_repair_array.sh";
  const std::string whole = path("slurm_whole.h5");
  ASSERT_EQ(declash({"repair", input(), "-o", whole, "-q"}).exit_code, 0);
  const std::string out = path("slurm_out.h5");
  // the tasks of `sbatch --array=0-3`, one after another (ids in any order)
  for (const int id : {2, 0, 3, 1}) {
    EXPECT_FALSE(fs::exists(out)) << "merged before every part was done";
    const ProcessResult r =
        run_process({"/bin/bash", script, input(), out},
                    with_env(with_declash_on_path({"SLURM_ARRAY_TASK_ID=" + std::to_string(id), "SLURM_ARRAY_TASK_COUNT=4",
                                                   "SLURM_ARRAY_TASK_MIN=0", "SLURM_ARRAY_TASK_MAX=3", "SLURM_CPUS_PER_TASK=2"})));
    ASSERT_EQ(r.exit_code, 0) << r.describe();
  }
  ASSERT_TRUE(fs::exists(out));
  EXPECT_TRUE(read_bytes(out) == read_bytes(whole));
}

TEST_F(Parts, KubernetesIndexedJobExampleEndsWithTheMerge) {
  const std::string manifest = std::string(DECLASH_SOURCE_DIR) + "/examples/cluster/k8s_indexed_job.yaml";
  const std::string script = script_between_markers(manifest);
  ASSERT_NE(script.find("--part \"auto/$COUNT\""), std::string::npos) << script;
  const std::string whole = path("k8s_whole.h5");
  ASSERT_EQ(declash({"repair", input(), "-o", whole, "-q"}).exit_code, 0);
  const std::string out = path("k8s_out.h5");
  for (const int index : {3, 1, 0, 2}) {
    EXPECT_FALSE(fs::exists(out));
    const ProcessResult r = run_process(
        {"/bin/bash", "-c", script},
        with_env(with_declash_on_path({"JOB_COMPLETION_INDEX=" + std::to_string(index), "INPUT=" + input(), "OUTPUT=" + out,
                                       "PARTS=" + path("k8s_parts"), "COUNT=4"})));
    ASSERT_EQ(r.exit_code, 0) << r.describe();
  }
  ASSERT_TRUE(fs::exists(out));
  EXPECT_TRUE(read_bytes(out) == read_bytes(whole));
}

}  // namespace
}  // namespace declash
