#include "io/shapes_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "io/error.hpp"
#include "io/srdf.hpp"

namespace declash::io {
namespace {

void expect_refused(const std::string& text, const std::string& needle) {
  try {
    (void)parse_shapes_json(text, "s.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("s.json"), std::string::npos) << e.what();
  }
}

TEST(ShapesFile, ParsesRulesInOrder) {
  const engine::CollisionShapes s = parse_shapes_json(
      R"({"format": "declash.shapes", "version": 1, "base": "body",
          "shapes": [{"joint": "*Twist*", "sphere": "none", "capsule": "none"},
                     {"joint": "L_Wrist", "sphere": 0.03},
                     {"joint": "L_Elbow", "capsule": 0.035}]})",
      "s.json");
  EXPECT_EQ(s.source, engine::ShapeSource::file);
  EXPECT_EQ(s.base, engine::ShapeSource::body);
  ASSERT_EQ(s.rules.size(), 3u);
  EXPECT_EQ(s.rules[0].pattern, "*Twist*");
  EXPECT_TRUE(s.rules[0].sphere_none && s.rules[0].capsule_none);
  EXPECT_FLOAT_EQ(s.rules[1].sphere, 0.03f);
  EXPECT_LT(s.rules[1].capsule, 0.0f);  // not set
  EXPECT_FLOAT_EQ(s.rules[2].capsule, 0.035f);
}

TEST(ShapesFile, RefusesBadEntriesNamingThem) {
  expect_refused("{", "not valid JSON");
  expect_refused(R"({"shapes": [{"joint": "A", "sphere": -0.1}]})", "shapes[0].sphere");
  expect_refused(R"({"shapes": [{"joint": "A", "sphere": 0.1}, {"joint": "B", "radius": 0.1}]})", "shapes[1].radius");
  expect_refused(R"({"shapes": [{"joint": "A", "sphere": "big"}]})", "shapes[0].sphere");
  expect_refused(R"({"shapes": [{"sphere": 0.1}]})", "shapes[0].joint");
  expect_refused(R"({"shapes": [{"joint": "A"}]})", "sets neither");
  expect_refused(R"({"base": "robot", "shapes": []})", "base");
  expect_refused(R"({"shape": []})", "unknown key");
}

TEST(ShapesFile, MissingFileIsMissingInput) {
  try {
    (void)read_shapes_file("/nonexistent/shapes.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::missing_input);
  }
}

TEST(Srdf, WrittenPairsReadBack) {
  const std::vector<SrdfPair> pairs = {{"L_Hip", "R_Hip", "Adjacent"}, {"Head", "Jaw-Teeth", "Rigid"},
                                       {"a&b", "c\"d", "User"}};
  const auto path = std::filesystem::temp_directory_path() / ("declash_srdf_test_" + std::to_string(::getpid()) + ".srdf");
  {
    std::ofstream out(path);
    out << format_srdf("Pelvis", pairs);
  }
  const std::vector<SrdfPair> back = read_srdf(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(back[i].link1, pairs[i].link1);
    EXPECT_EQ(back[i].link2, pairs[i].link2);
    EXPECT_EQ(back[i].reason, pairs[i].reason);
  }
}

TEST(Srdf, ReadsMoveItFilesAndRefusesBadOnes) {
  const auto path = std::filesystem::temp_directory_path() / ("declash_srdf_in_" + std::to_string(::getpid()) + ".srdf");
  {
    std::ofstream out(path);
    out << "<?xml version=\"1.0\"?>\n<robot name=\"g1\">\n  <group name=\"arm\"/>\n"
           "  <disable_collisions link1=\"pelvis\" link2=\"torso\" reason=\"Adjacent\"/>\n"
           "  <disable_collisions link1=\"head\" reason=\"Never\"/>\n</robot>\n";
  }
  try {
    (void)read_srdf(path.string());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    EXPECT_NE(std::string(e.what()).find("<disable_collisions> 1"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    out << "<robot name=\"g1\"><disable_collisions link1=\"pelvis\" link2=\"torso\" reason=\"Adjacent\"/></robot>";
  }
  const std::vector<SrdfPair> ok = read_srdf(path.string());
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].link2, "torso");
  {
    std::ofstream out(path);
    out << "<robot><unclosed";
  }
  EXPECT_THROW((void)read_srdf(path.string()), Error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace declash::io
