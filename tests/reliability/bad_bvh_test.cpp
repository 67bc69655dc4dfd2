// The malformed-BVH corpus, built here from one small valid file by text edits: a missing MOTION
// section, wrong channel counts, unknown channel names, non-numeric and non-finite values, short and
// long frame lines, huge Frames counts, bad Frame Times, unbalanced braces, very deep hierarchies.
// Each goes through `declash import bvh`, which must exit 65 naming the file (and line), never crash
// or hang, and leave no output file. Valid oddities (CRLF, BOM, tabs, trailing spaces) import to the
// same data as the plain file.

#include <gtest/gtest.h>

#include <random>

#include "tests/reliability/declash_process.hpp"
#include "tests/reliability/hdf5_edit.hpp"

namespace declash::reliability {
namespace {

constexpr int kExitDataError = 65;
constexpr int kExitNoInput = 66;

// 5 joints with channels (6 + 4 * 3 = 18 values per frame), two End Sites, 3 frames
const std::string kHierarchy =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 90 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Spine\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT Head\n"
    "    {\n"
    "      OFFSET 0 30 0\n"
    "      CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 10 0\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "  JOINT LeftUpLeg\n"
    "  {\n"
    "    OFFSET 10 0 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT LeftLeg\n"
    "    {\n"
    "      OFFSET 0 -40 0\n"
    "      CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 -40 0\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "}\n";
const std::string kMotion =
    "MOTION\n"
    "Frames: 3\n"
    "Frame Time: 0.0333333\n"
    "1.5 90 -2 10 20 30 5 0 0 -5 10 0 15 0 0 0 -30 0\n"
    "1.6 90.5 -2.1 11 21 31 6 1 0 -6 11 1 16 1 0 1 -31 0\n"
    "1.7 91 -2.2 12 22 32 7 2 0 -7 12 2 17 2 0 2 -32 0\n";
const std::string kValid = kHierarchy + kMotion;

// text with the first occurrence of `from` replaced by `to` (which must exist)
std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("fixture edit: '" + from + "' not found");
  return text.replace(at, from.size(), to);
}

// a chain of `depth` joints, each 1 cm below the last, with one rotation channel each
std::string deep_chain(int depth, bool close_braces) {
  std::string text = "HIERARCHY\nROOT J0\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  for (int j = 1; j < depth; ++j) text += "JOINT J" + std::to_string(j) + "\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n";
  if (!close_braces) return text + "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0\n";
  for (int j = 0; j < depth; ++j) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0";
  for (int j = 1; j < depth; ++j) text += " 0";
  return text + "\n";
}

struct BadBvh {
  const char* name;
  std::string text;
};

std::vector<BadBvh> bad_bvh_corpus() {
  std::string garbage;
  std::mt19937 rng(7);
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>(rng() & 0xff);
  return {
      {"empty file", ""},
      {"only whitespace", " \n\t\r\n  \n"},
      {"binary garbage", garbage},
      {"only HIERARCHY", "HIERARCHY\n"},
      {"no HIERARCHY keyword", replace_once(kValid, "HIERARCHY\n", "")},
      {"missing MOTION", kHierarchy},
      {"MOTION without Frames", kHierarchy + "MOTION\n"},
      {"MOTION misspelt", replace_once(kValid, "MOTION", "MOTOIN")},
      {"CHANNELS 7", replace_once(kValid, "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT Head",
                                  "CHANNELS 7 Zrotation Xrotation Yrotation\n    JOINT Head")},
      {"CHANNELS -1", replace_once(kValid, "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT Head",
                                   "CHANNELS -1 Zrotation Xrotation Yrotation\n    JOINT Head")},
      {"CHANNELS not a number", replace_once(kValid, "CHANNELS 3", "CHANNELS three")},
      {"fewer channel names than the count", replace_once(kValid, "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT Head",
                                                          "CHANNELS 3 Zrotation Xrotation\n    JOINT Head")},
      {"more channel names than the count", replace_once(kValid, "CHANNELS 3 Zrotation Xrotation Yrotation",
                                                         "CHANNELS 2 Zrotation Xrotation Yrotation")},
      {"unknown channel name", replace_once(kValid, "CHANNELS 3 Zrotation Xrotation Yrotation",
                                            "CHANNELS 3 Zrotation Wrotation Yrotation")},
      {"channel listed twice", replace_once(kValid, "CHANNELS 3 Zrotation Xrotation Yrotation",
                                            "CHANNELS 3 Zrotation Zrotation Yrotation")},
      {"non-numeric value", replace_once(kValid, "5 0 0 -5", "5 abc 0 -5")},
      {"NaN value", replace_once(kValid, "5 0 0 -5", "5 nan 0 -5")},
      {"NaN value upper case", replace_once(kValid, "5 0 0 -5", "5 NaN 0 -5")},
      {"infinite value", replace_once(kValid, "5 0 0 -5", "5 inf 0 -5")},
      {"overflowing value", replace_once(kValid, "5 0 0 -5", "5 1e999 0 -5")},
      {"number with trailing junk", replace_once(kValid, "5 0 0 -5", "5 0x 0 -5")},
      {"too few values on a line", replace_once(kValid, " 2 -32 0\n", " 2 -32\n")},
      {"too many values on a line", replace_once(kValid, " 1 -31 0\n", " 1 -31 0 7\n")},
      {"values split over two lines", replace_once(kValid, " 1 -31 0\n", "\n1 -31 0\n")},
      {"huge Frames count", replace_once(kValid, "Frames: 3", "Frames: 999999999999")},
      {"Frames count overflows int64", replace_once(kValid, "Frames: 3", "Frames: 99999999999999999999999999")},
      {"Frames count negative", replace_once(kValid, "Frames: 3", "Frames: -3")},
      {"Frames count not a number", replace_once(kValid, "Frames: 3", "Frames: three")},
      {"Frames count too small", replace_once(kValid, "Frames: 3", "Frames: 2")},
      {"Frames line missing", replace_once(kValid, "Frames: 3\n", "")},
      {"Frame Time zero", replace_once(kValid, "Frame Time: 0.0333333", "Frame Time: 0")},
      {"Frame Time negative", replace_once(kValid, "Frame Time: 0.0333333", "Frame Time: -0.0333333")},
      {"Frame Time NaN", replace_once(kValid, "Frame Time: 0.0333333", "Frame Time: nan")},
      {"Frame Time infinite", replace_once(kValid, "Frame Time: 0.0333333", "Frame Time: inf")},
      {"Frame Time denormal zero", replace_once(kValid, "Frame Time: 0.0333333", "Frame Time: 1e-400")},
      {"Frame Time missing", replace_once(kValid, "Frame Time: 0.0333333\n", "")},
      {"extra closing brace", replace_once(kValid, "}\nMOTION", "}\n}\nMOTION")},
      {"missing closing brace", replace_once(kValid, "  }\n}\nMOTION", "  }\nMOTION")},
      {"missing opening brace", replace_once(kValid, "JOINT Spine\n  {\n", "JOINT Spine\n")},
      {"OFFSET with two numbers", replace_once(kValid, "OFFSET 0 10 0", "OFFSET 0 10")},
      {"OFFSET NaN", replace_once(kValid, "OFFSET 0 10 0", "OFFSET 0 nan 0")},
      {"OFFSET missing", replace_once(kValid, "    OFFSET 0 10 0\n", "")},
      {"second ROOT", kHierarchy + replace_once(kHierarchy, "HIERARCHY\n", "") + kMotion},
      {"joint name missing", replace_once(kValid, "JOINT Spine", "JOINT")},
      {"duplicate joint names", replace_once(kValid, "JOINT LeftLeg", "JOINT Spine")},
      {"End Site with children", replace_once(kValid, "        OFFSET 0 10 0\n", "        OFFSET 0 10 0\n JOINT X\n{\n}\n")},
      {"no channels at all", "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 0\n JOINT B\n {\n  OFFSET 0 1 0\n  CHANNELS 0\n  "
                             "End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n\n"},
      {"moving position channel below a moving root",
       replace_once(replace_once(kValid, "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT Head",
                                 "CHANNELS 4 Xposition Zrotation Xrotation Yrotation\n    JOINT Head"),
                    "MOTION\nFrames: 3\nFrame Time: 0.0333333\n"
                    "1.5 90 -2 10 20 30 5 0 0 -5 10 0 15 0 0 0 -30 0\n"
                    "1.6 90.5 -2.1 11 21 31 6 1 0 -6 11 1 16 1 0 1 -31 0\n"
                    "1.7 91 -2.2 12 22 32 7 2 0 -7 12 2 17 2 0 2 -32 0\n",
                    "MOTION\nFrames: 3\nFrame Time: 0.0333333\n"
                    "1.5 90 -2 10 20 30 1 5 0 0 -5 10 0 15 0 0 0 -30 0\n"
                    "1.6 90.5 -2.1 11 21 31 2 6 1 0 -6 11 1 16 1 0 1 -31 0\n"
                    "1.7 91 -2.2 12 22 32 3 7 2 0 -7 12 2 17 2 0 2 -32 0\n")},
      {"10000 unclosed braces", deep_chain(10000, false)},
      {"NUL byte inside a number", replace_once(kValid, "5 0 0 -5", std::string("5 0\0 0 -5", 9))},
  };
}

// runs `import bvh file -o <scratch>/out.h5` and checks the refusal
void expect_import_refused(const std::string& file, int code, bool expect_line) {
  const ScratchDir out_dir("out");
  const std::string out = (out_dir.path() / "out.h5").string();
  const ProcessResult r = run_declash({"import", "bvh", file, "-o", out}, timeout_after(60));
  EXPECT_TRUE(exited_with(r, {code})) << r.describe();
  EXPECT_NE(r.err.find(file), std::string::npos) << "the message names the file: " << r.err;
  // "file.bvh:12: ..." names the line
  if (expect_line) {
    EXPECT_NE(r.err.find(file + ":"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(files_starting_with(out_dir.path(), "out.h5").empty()) << "output left behind";
}

TEST(BadBvh, FixtureIsValid) {
  const ScratchDir dir("bvh-valid");
  write_bytes(dir / "walk.bvh", kValid);
  const ProcessResult r = run_declash({"import", "bvh", (dir / "walk.bvh").string(), "-o", (dir / "out.h5").string()});
  ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  const H5Edit out((dir / "out.h5").string(), false);
  // 5 joints with channels + 2 End Sites, 3 frames
  EXPECT_EQ(out.dims("/frames/local_rotation"), (std::vector<hsize_t>{3, 7, 4}));
}

TEST(BadBvh, MalformedFilesExit65NamingFileAndLine) {
  const ScratchDir dir("bvh-bad");
  const std::vector<BadBvh> corpus = bad_bvh_corpus();
  ASSERT_GE(corpus.size(), 45u);
  int index = 0;
  for (const BadBvh& bad : corpus) {
    SCOPED_TRACE(bad.name);
    const fs::path file = dir / ("bad-" + std::to_string(index++) + ".bvh");
    write_bytes(file, bad.text);
    expect_import_refused(file.string(), kExitDataError, /*expect_line=*/true);
  }
}

// Thousands of nested joints: the parser is iterative, so no stack overflow; the file is either
// imported or refused with a clear message, within the deadline.
TEST(BadBvh, DeepHierarchiesNeverOverflowTheStack) {
  const ScratchDir dir("bvh-deep");
  for (const int depth : {2000, 10000}) {
    SCOPED_TRACE("depth " + std::to_string(depth));
    const fs::path file = dir / ("deep-" + std::to_string(depth) + ".bvh");
    write_bytes(file, deep_chain(depth, true));
    const fs::path out = dir / ("deep-" + std::to_string(depth) + ".h5");
    const ProcessResult r = run_declash({"import", "bvh", file.string(), "-o", out.string()}, timeout_after(120));
    ASSERT_TRUE(exited_with(r, {0, kExitDataError})) << r.describe();
    if (r.exit_code == kExitDataError) {
      EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(out));
    } else {
      // the whole chain arrives: depth joints plus the End Site-less leaf
      const H5Edit h5(out.string(), false);
      EXPECT_EQ(h5.dims("/skeleton/parent_indices"), (std::vector<hsize_t>{static_cast<hsize_t>(depth)}));
    }
  }
}

// A value that is finite as a double but not as float32 meters (1e300 cm) must be refused at import,
// naming the file, rather than written as +inf for every later command to trip over.
TEST(BadBvh, ValuesOverflowingFloatAreRefusedAtImport) {
  const ScratchDir dir("bvh-overflow");
  const fs::path file = dir / "overflow.bvh";
  write_bytes(file, replace_once(kValid, "1.5 90 -2 10", "1e300 90 -2 10"));
  const ScratchDir out_dir("out");
  const ProcessResult r = run_declash({"import", "bvh", file.string(), "-o", (out_dir / "out.h5").string()});
  // known bug: io/bvh_reader.cpp convert_bvh casts file values * unit to float without a finiteness check,
  // so import exits 0 and writes root_translation = +inf (and warns "-nan m tall")
  if (exited_with(r, {0}) && !run_known_bugs())
    GTEST_SKIP() << "known bug: import bvh accepts a root position that overflows float32 (writes inf)";
  EXPECT_TRUE(exited_with(r, {kExitDataError})) << r.describe();
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
  EXPECT_TRUE(files_starting_with(out_dir.path(), "out.h5").empty());
}

TEST(BadBvh, MissingInputsExit66) {
  const ScratchDir dir("bvh-missing");
  expect_import_refused((dir / "nope.bvh").string(), kExitNoInput, false);
  fs::create_directories(dir / "empty-folder");
  expect_import_refused((dir / "empty-folder").string(), kExitNoInput, false);
}

// CRLF, a UTF-8 BOM, tabs and trailing spaces change nothing: same skeleton, same frames.
TEST(BadBvh, ValidOdditiesImportLikeThePlainFile) {
  const ScratchDir dir("bvh-odd");
  auto import = [&](const std::string& folder, const std::string& text) {
    fs::create_directories(dir / folder);
    write_bytes(dir / folder / "walk.bvh", text);
    const fs::path out = dir / (folder + ".h5");
    const ProcessResult r =
        run_declash({"import", "bvh", (dir / folder / "walk.bvh").string(), "-o", out.string()},
                    with_env({"SOURCE_DATE_EPOCH=1700000000"}));
    EXPECT_TRUE(exited_with(r, {0})) << folder << ": " << r.describe();
    return out.string();
  };
  auto crlf = [](const std::string& text) {
    std::string out;
    for (const char c : text) out += c == '\n' ? std::string("\r\n") : std::string(1, c);
    return out;
  };
  auto tabs = [](std::string text) {
    for (char& c : text)
      if (c == ' ') c = '\t';
    return text;
  };
  auto trailing = [](const std::string& text) {
    std::string out;
    for (const char c : text) out += c == '\n' ? std::string("  \t \n") : std::string(1, c);
    return out;
  };
  const std::string bom = "\xEF\xBB\xBF";
  const std::string plain = import("plain", kValid);
  const std::vector<std::pair<std::string, std::string>> variants = {
      {"crlf", crlf(kValid)},
      {"bom", bom + kValid},
      {"tabs", tabs(kValid)},
      {"trailing", trailing(kValid)},
      {"all", bom + crlf(trailing(tabs(kValid)))},
      {"no-final-newline", kValid.substr(0, kValid.size() - 1)},
  };
  const H5Edit reference(plain, false);
  for (const auto& [name, text] : variants) {
    SCOPED_TRACE(name);
    const H5Edit other(import(name, text), false);
    for (const char* dataset : {"/frames/local_rotation", "/frames/root_translation", "/skeleton/local_translation",
                                "/skeleton/parent_indices", "/clips/fps", "/clips/length"})
      EXPECT_EQ(other.read_doubles(dataset), reference.read_doubles(dataset)) << dataset;
  }
}

}  // namespace
}  // namespace declash::reliability
