// The README's promises, checked: its h5py snippet runs on a repaired file, and its Quick start holds
// exactly two commands.

#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/process.hpp"

namespace declash {
namespace {

using test::read_bytes;
using test::run_process;

std::string readme() { return read_bytes(std::string(DECLASH_SOURCE_DIR) + "/README.md"); }

// The fenced block of the given language that follows `marker`.
std::string fenced_block_after(const std::string& text, const std::string& marker, const std::string& language) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) return {};
  const std::string fence = "```" + language + "\n";
  const std::size_t begin = text.find(fence, at);
  if (begin == std::string::npos) return {};
  const std::size_t end = text.find("```", begin + fence.size());
  return text.substr(begin + fence.size(), end - begin - fence.size());
}

std::string python_with_h5py() {
  for (const char* python : {"/usr/bin/python3", "python3"}) {
    const std::string path = python[0] == '/' ? python : "/usr/bin/env";
    std::vector<std::string> args = {path};
    if (python[0] != '/') args.emplace_back(python);
    args.insert(args.end(), {"-c", "import h5py, numpy"});
    if (run_process(args).exit_code == 0) return python;
  }
  return {};
}

TEST(Readme, QuickStartHoldsExactlyTwoCommands) {
  const std::string block = fenced_block_after(readme(), "## Quick start", "sh");
  ASSERT_FALSE(block.empty());
  int lines = 0;
  for (char c : block) lines += c == '\n';
  EXPECT_EQ(lines, 2) << block;
  EXPECT_EQ(readme().find("## Quick start"), readme().find("## "));  // the first section
}

TEST(Readme, H5pySnippetRunsOnARepairedFile) {
  const std::string python = python_with_h5py();
  if (python.empty()) GTEST_SKIP() << "no python3 with h5py and numpy (Debian: python3-h5py)";
  const std::string snippet = fenced_block_after(readme(), "readme-snippet", "python");
  ASSERT_FALSE(snippet.empty());
  test::ScratchDir dir("readme");
  const std::string exe = DECLASH_EXE;
  ASSERT_EQ(run_process({exe, "generate", "-o", dir.file("in.h5"), "--frames", "2000", "--clips", "5", "--colliding", "0.3", "-q"}).exit_code, 0);
  ASSERT_EQ(run_process({exe, "repair", dir.file("in.h5"), "-o", dir.file("out.h5"), "-q"}).exit_code, 0);
  std::ofstream(dir.file("snippet.py")) << snippet;
  std::vector<std::string> args = {python[0] == '/' ? python : "/usr/bin/env"};
  if (python[0] != '/') args.push_back(python);
  args.insert(args.end(), {dir.file("snippet.py"), dir.file("out.h5")});
  const test::ProcessResult r = run_process(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2000 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("repaired, quaternions xyzw"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("clips were clean to begin with"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace declash
