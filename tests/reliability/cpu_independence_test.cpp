// The same repair gives the same bytes whatever the CPU offers: the real binary run with each kernel
// variant (DECLASH_ISA=baseline and avx2) and with glibc told to hide FMA, AVX2 and AVX from its own
// dispatch (GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX, the glibc 2.33+ spelling; libm then runs
// its plain SSE2 sin/cos/atan2 variants), all writing byte-identical files. Before engine/portable_math,
// method separate called libm's sin, cos and atan2, whose per-CPU variants may differ in the last bit.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/batch_engine.hpp"
#include "tests/reliability/declash_process.hpp"

namespace declash::reliability {
namespace {

const std::string kEpoch = "SOURCE_DATE_EPOCH=1700000000";
const std::string kMaskedLibm = "GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX";

struct Environment {
  std::string name;
  std::vector<std::string> env;
};

std::vector<Environment> environments() {
  std::vector<Environment> list = {
      {"default", {kEpoch}},
      {"DECLASH_ISA=baseline", {kEpoch, "DECLASH_ISA=baseline"}},
      {"glibc without FMA/AVX2/AVX", {kEpoch, kMaskedLibm}},
      {"glibc without FMA/AVX2/AVX, DECLASH_ISA=baseline", {kEpoch, kMaskedLibm, "DECLASH_ISA=baseline"}},
  };
  if (engine::cpu_has_avx2()) list.push_back({"DECLASH_ISA=avx2", {kEpoch, "DECLASH_ISA=avx2"}});
  return list;
}

TEST(CpuIndependence, RepairWritesIdenticalBytesForEveryIsaAndLibmVariant) {
  const ScratchDir dir("cpu-independence");
  const std::string input = (dir / "corpus.h5").string();
  const ProcessResult g = run_declash(
      {"generate", "-o", input, "--frames", "6000", "--clips", "4", "--seed", "5", "--colliding", "0.3", "-q"},
      with_env({kEpoch}));
  ASSERT_TRUE(exited_with(g, {0})) << g.describe();
  // every run writes the same path (the provenance records the command line), renamed after each run
  const std::string output = (dir / "out.h5").string();
  for (const std::string method : {"separate", "seed"}) {
    SCOPED_TRACE("method " + method);
    std::string reference;
    std::string reference_name;
    for (const Environment& e : environments()) {
      SCOPED_TRACE(e.name);
      const ProcessResult r =
          run_declash({"repair", input, "-o", output, "--method", method, "--threads", "2", "-q"}, with_env(e.env));
      ASSERT_TRUE(exited_with(r, {0})) << r.describe();
      const std::string bytes = read_bytes(output);
      ASSERT_GT(bytes.size(), 100000u);
      fs::remove(output);
      if (reference.empty()) {
        reference = bytes;
        reference_name = e.name;
        continue;
      }
      EXPECT_TRUE(bytes == reference) << "output differs from the " << reference_name << " run";
    }
  }
}

}  // namespace
}  // namespace declash::reliability
