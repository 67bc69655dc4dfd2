// Tests of io/bvh_reader: FK of a converted clip against a direct evaluation of the text (4x4 matrices
// built from the file's numbers by an independent parser), hand-computed channel orders, the root
// promotion, and a clear io::Error for every kind of malformed file.

#include "io/bvh_reader.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <map>
#include <random>
#include <sstream>

#include "engine/scalar_reference.hpp"
#include "io/error.hpp"
#include "tests/io/bvh_test_support.hpp"

namespace declash::io {
namespace {

using namespace bvh_test;

BvhClip read_text(const std::string& text, const LengthUnit& unit = centimeters(),
                  std::vector<std::string>* warnings = nullptr) {
  return convert_bvh(parse_bvh(text, "test.bvh"), unit, warnings);
}

// a random skeleton: random rotation channel orders and subsets, constant position channels on some
// joints, the root's six channels shuffled, End Sites on leaves; values in cm and degrees
std::string random_bvh(std::uint32_t seed, int joints, int frames) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> offset(-30.0, 30.0), angle(-180.0, 180.0), coin(0.0, 1.0);
  std::vector<int> parent(static_cast<std::size_t>(joints), -1);
  for (int j = 1; j < joints; ++j) parent[j] = std::uniform_int_distribution<int>(std::max(0, j - 3), j - 1)(rng);
  std::vector<std::vector<std::string>> channels(static_cast<std::size_t>(joints));
  std::vector<std::vector<double>> fixed(static_cast<std::size_t>(joints));  // constant position values
  for (int j = 0; j < joints; ++j) {
    std::vector<std::string> rot = {"Xrotation", "Yrotation", "Zrotation"};
    std::shuffle(rot.begin(), rot.end(), rng);
    rot.resize(static_cast<std::size_t>(j == 0 ? 3 : std::uniform_int_distribution<int>(0, 3)(rng)));
    std::vector<std::string> c = rot;
    if (j == 0 || coin(rng) < 0.3) {
      for (const char* p : {"Xposition", "Yposition", "Zposition"}) c.push_back(p);
      for (int k = 0; k < 3; ++k) fixed[j].push_back(offset(rng));
    }
    std::shuffle(c.begin(), c.end(), rng);
    channels[j] = c;
  }
  // write the hierarchy depth first, children in index order
  std::vector<std::vector<int>> kids(static_cast<std::size_t>(joints));
  for (int j = 1; j < joints; ++j) kids[parent[j]].push_back(j);
  std::ostringstream s;
  s.precision(17);
  s << "HIERARCHY\n";
  std::vector<int> order;
  std::vector<std::pair<int, bool>> work{{0, false}};  // (joint, children written)
  while (!work.empty()) {
    auto [j, done] = work.back();
    work.pop_back();
    if (done) {
      if (kids[j].empty()) s << "End Site\n{\nOFFSET " << offset(rng) << " " << offset(rng) << " 0\n}\n";
      s << "}\n";
      continue;
    }
    order.push_back(j);
    s << (j == 0 ? "ROOT" : "JOINT") << " J" << j << "\n{\nOFFSET " << offset(rng) << " " << offset(rng) << " "
      << offset(rng) << "\nCHANNELS " << channels[j].size();
    for (const std::string& c : channels[j]) s << " " << c;
    s << "\n";
    work.push_back({j, true});
    for (auto it = kids[j].rbegin(); it != kids[j].rend(); ++it) work.push_back({*it, false});
  }
  s << "MOTION\nFrames: " << frames << "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    for (int j : order) {
      int p = 0;
      for (const std::string& c : channels[j]) {
        if (c.substr(1) == "position") {
          // the root moves; other joints' position channels are constant
          s << fixed[j][p++] + (j == 0 ? 10.0 * f : 0.0) << " ";
        } else {
          s << angle(rng) << " ";
        }
      }
    }
    s << "\n";
  }
  return s.str();
}

TEST(BvhReader, FkMatchesDirectEulerEvaluationForRandomChannelOrders) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const std::string text = random_bvh(seed, 14, 5);
    const BvhClip clip = read_text(text);
    EXPECT_LT(max_position_error(direct_positions(text, 0.01), clip_positions(clip)), 1e-5);
    // every joint and End Site of the file is a stored joint
    EXPECT_EQ(clip_positions(clip).size(), direct_positions(text, 0.01).size());
  }
}

TEST(BvhReader, ComposesRotationsInTheListedOrder) {
  // R = Rz(90) * Rx(90) takes the child offset (0, 0, 1) to (1, 0, 0); Rx(90) * Rz(90) takes it to (0, -1, 0)
  auto tip = [](const std::string& order) {
    const std::string text = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 2 " + order +
                             "\nEnd Site\n{\nOFFSET 0 0 100\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n90 90\n";
    const BvhClip clip = read_text(text);
    return clip_positions(clip).at("A_end")[0];
  };
  EXPECT_LT((tip("Zrotation Xrotation") - Eigen::Vector3d(1, 0, 0)).norm(), 1e-6);
  EXPECT_LT((tip("Xrotation Zrotation") - Eigen::Vector3d(0, -1, 0)).norm(), 1e-6);
}

TEST(BvhReader, RootWithoutPositionChannelsStaysAtItsOffset) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\nOFFSET 1 2 3\nCHANNELS 1 Yrotation\nJOINT B\n{\nOFFSET 10 0 0\n}\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.04\n0\n90\n";
  const BvhClip clip = read_text(text);
  EXPECT_EQ(clip.skeleton.joint_name, (std::vector<std::string>{"A", "B"}));
  const Positions x = clip_positions(clip);
  EXPECT_LT((x.at("A")[1] - Eigen::Vector3d(0.01, 0.02, 0.03)).norm(), 1e-7);
  // Ry(90) takes +x to -z
  EXPECT_LT((x.at("B")[1] - Eigen::Vector3d(0.01, 0.02, 0.03 - 0.1)).norm(), 1e-7);
  EXPECT_FLOAT_EQ(clip.fps, 25.0f);
}

TEST(BvhReader, EndSitesBecomeLeafJointsNamedAfterTheirParent) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
      "JOINT Head\n{\nOFFSET 0 50 0\nCHANNELS 0\nEnd Site\n{\nOFFSET 0 20 0\n}\n}\n"
      "JOINT Head_end\n{\nOFFSET 0 -90 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 100 0\n";
  const BvhClip clip = read_text(text);
  // a joint already named Head_end keeps its name; the End Site gets the next free one
  EXPECT_EQ(clip.skeleton.joint_name, (std::vector<std::string>{"Hips", "Head", "Head_end2", "Head_end"}));
  EXPECT_EQ(clip.skeleton.joint_parent, (std::vector<std::int32_t>{-1, 0, 1, 0}));
  EXPECT_FLOAT_EQ(clip.skeleton.joint_offset[3 * 2 + 1], 0.2f);
  const float* q = &clip.local_rotation[4 * 2];
  EXPECT_EQ(q[0], 1.0f);
  EXPECT_EQ(q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 0.0f);
}

TEST(BvhReader, ConstantPositionChannelsOfNonRootJointsBecomeTheirOffset) {
  const std::string text =
      "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
      "JOINT C\n{\nOFFSET 7 7 7\nCHANNELS 3 Xposition Zposition Yrotation\nEnd Site\n{\nOFFSET 1 0 0\n}\n}\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0 5 6 0\n1 0 0 5 6 30\n";
  const BvhClip clip = read_text(text);
  // the channels replace the OFFSET; the axis without a channel reads 0 (as Blender reads it)
  EXPECT_FLOAT_EQ(clip.skeleton.joint_offset[3], 0.05f);
  EXPECT_FLOAT_EQ(clip.skeleton.joint_offset[4], 0.0f);
  EXPECT_FLOAT_EQ(clip.skeleton.joint_offset[5], 0.06f);
  EXPECT_TRUE(clip.promoted_root.empty());
  EXPECT_LT(max_position_error(direct_positions(text, 0.01), clip_positions(clip)), 1e-7);
}

// a Bandai-Namco-like file: a static joint_Root (here with a fixed rotation and offset, to test the
// fold) and the body's translation on the position channels of Hips
std::string static_root_file(const std::string& root_extra_child = "") {
  return "HIERARCHY\nROOT joint_Root\n{\nOFFSET 5 0 -3\n"
         "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
         "JOINT Hips\n{\nOFFSET 0 90 -400\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
         "JOINT Spine\n{\nOFFSET 15 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
         "End Site\n{\nOFFSET 10 0 0\n}\n}\n}\n" +
         root_extra_child +
         "}\nMOTION\nFrames: 3\nFrame Time: 0.0333333\n"
         "1 2 3 30 10 -20  0 90 0 0 0 0  15 0 0 5 0 0\n"
         "1 2 3 30 10 -20  5 91 -2 10 20 30  15 0 0 -5 40 0\n"
         "1 2 3 30 10 -20  9 92 -4 20 40 60  15 0 0 0 0 90\n";
}

TEST(BvhReader, MovingHipsUnderStaticRootBecomesTheStoredRoot) {
  std::vector<std::string> warnings;
  const std::string text = static_root_file();
  const BvhClip clip = read_text(text, centimeters(), &warnings);
  EXPECT_EQ(clip.promoted_root, "Hips");
  EXPECT_EQ(clip.dropped_joints, (std::vector<std::string>{"joint_Root"}));
  EXPECT_EQ(clip.skeleton.joint_name, (std::vector<std::string>{"Hips", "Spine", "Spine_end"}));
  // (a second warning says the tiny test body is too short for cm)
  ASSERT_GE(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("test.bvh: 'Hips' carries the body's translation", 0), 0u) << warnings[0];
  // the stored skeleton reproduces the file's global positions of every kept joint
  EXPECT_LT(max_position_error(direct_positions(text, 0.01), clip_positions(clip)), 1e-6);
}

TEST(BvhReader, RefusesMovingPositionChannelsThatCannotBeRepresented) {
  // a static ancestor with a second child: that child would have to move with the new root
  const std::string sibling = "JOINT Prop\n{\nOFFSET 1 1 1\nCHANNELS 0\n}\n";
  try {
    read_text(static_root_file(sibling));
    FAIL() << "expected io::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    const std::string m = e.what();
    EXPECT_NE(m.find("test.bvh:6:"), std::string::npos) << m;  // the line of JOINT Hips
    EXPECT_NE(m.find("'Hips'"), std::string::npos) << m;
    EXPECT_NE(m.find("other children"), std::string::npos) << m;
  }
  // a moving joint under a moving root
  const std::string text =
      "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
      "JOINT C\n{\nOFFSET 0 0 0\nCHANNELS 1 Yposition\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0 1\n1 0 0 2\n";
  try {
    read_text(text);
    FAIL() << "expected io::Error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("test.bvh:6:"), std::string::npos) << m;
    EXPECT_NE(m.find("'R' moves too"), std::string::npos) << m;
  }
}

TEST(BvhReader, CrlfBomTabsAndTrailingSpacesReadTheSame) {
  const std::string plain = random_bvh(7, 8, 3);
  std::string messy = "\xEF\xBB\xBF";
  for (char c : plain) {
    if (c == '\n') messy += " \t \r\n";
    else if (c == ' ') messy += "\t ";
    else messy += c;
  }
  const BvhClip a = read_text(plain), b = read_text(messy);
  EXPECT_EQ(a.skeleton.joint_name, b.skeleton.joint_name);
  EXPECT_EQ(a.skeleton.joint_offset, b.skeleton.joint_offset);
  EXPECT_EQ(a.local_rotation, b.local_rotation);
  EXPECT_EQ(a.root_translation, b.root_translation);
}

TEST(BvhReader, FrameTimeBecomesFps) {
  auto fps = [](const std::string& frame_time) {
    return read_text("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: " +
                     frame_time + "\n0\n")
        .fps;
  };
  EXPECT_EQ(fps("0.0333333"), 30.0f);  // printed with 6 digits: 30.00003 is meant as 30
  EXPECT_EQ(fps(".0083333"), 120.0f);
  EXPECT_EQ(fps("0.04"), 25.0f);
  EXPECT_FLOAT_EQ(fps("0.0333667"), static_cast<float>(1.0 / 0.0333667));  // 29.97 stays 29.97
}

TEST(BvhReader, ConvertsLengthsWithTheUnit) {
  const std::string text = random_bvh(3, 6, 2);
  const BvhClip cm = read_text(text);
  for (const char* name : {"m", "mm", "in", "0.056"}) {
    SCOPED_TRACE(name);
    const LengthUnit unit = *parse_length_unit(name);
    const BvhClip other = read_text(text, unit);
    const double ratio = unit.meters_per_unit / 0.01;
    for (std::size_t k = 0; k < cm.skeleton.joint_offset.size(); ++k) {
      const double expected = ratio * static_cast<double>(cm.skeleton.joint_offset[k]);
      EXPECT_NEAR(other.skeleton.joint_offset[k], expected, 1e-6 * std::abs(expected) + 1e-12);
    }
    EXPECT_LT(max_position_error(direct_positions(text, unit.meters_per_unit), clip_positions(other)),
              1e-5 * ratio);
  }
  EXPECT_FALSE(parse_length_unit("feet").has_value());
  EXPECT_FALSE(parse_length_unit("-1").has_value());
  EXPECT_FALSE(parse_length_unit("0").has_value());
  EXPECT_FALSE(parse_length_unit("0.1x").has_value());
  EXPECT_FALSE(parse_length_unit("nan").has_value());
}

TEST(BvhReader, WarnsWhenTheHeightLooksWrongForTheUnit) {
  // a 26-unit-tall body (a CMU-like file) is 0.26 m in cm and 1.46 m at 0.056 m per unit
  const std::string text = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
                           "JOINT Head\n{\nOFFSET 0 10 0\nEnd Site\n{\nOFFSET 0 6 0\n}\n}\n"
                           "JOINT Foot\n{\nOFFSET 0 -10 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
  std::vector<std::string> warnings;
  const BvhClip cm = read_text(text, centimeters(), &warnings);
  EXPECT_NEAR(cm.height, 0.26, 1e-6);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("0.26 m tall"), std::string::npos) << warnings[0];
  warnings.clear();
  read_text(text, *parse_length_unit("0.056"), &warnings);
  EXPECT_TRUE(warnings.empty());
}

struct Malformed {
  std::string what;
  std::string text;
  std::string expect;  // in the message, after "test.bvh:<line>: "
};

TEST(BvhReader, RejectsMalformedFilesNamingFileLineAndWhatWasExpected) {
  const std::string head = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
  const std::string tree = head + "JOINT B\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n}\n}\n";
  const std::string motion = "MOTION\nFrames: 2\nFrame Time: 0.1\n";
  const std::vector<Malformed> cases = {
      {"empty file", "", ":1: the file is empty"},
      {"missing MOTION", tree, ":12: missing MOTION"},
      {"too few channel names", head + "JOINT B\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation\n}\n}\n" + motion,
       ":9: CHANNELS 3 of 'B': expected channel name 3"},
      {"too many channel names", head + "JOINT B\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation Xrotation\n}\n}\n" + motion,
       ":9: 'B': more channel names than CHANNELS 1"},
      {"channel count out of range", head + "JOINT B\n{\nOFFSET 0 1 0\nCHANNELS 7 Zrotation\n}\n}\n" + motion,
       ":9: expected a channel count from 0 to 6"},
      {"unknown channel", head + "JOINT B\n{\nOFFSET 0 1 0\nCHANNELS 1 Wrotation\n}\n}\n" + motion,
       ":9: CHANNELS 1 of 'B': expected channel name 1 (Xposition"},
      {"short OFFSET", head + "JOINT B\n{\nOFFSET 0 1\nCHANNELS 1 Zrotation\n}\n}\n" + motion,
       ":9: expected 3 OFFSET numbers, got 'CHANNELS'"},
      {"non-numeric value", tree + motion + "0 0 0 0\n0 0 abc 0\n", ":16: value 3 of frame 2: expected a number, got 'abc'"},
      {"NaN value", tree + motion + "0 0 0 nan\n0 0 0 0\n", ":15: value 4 of frame 1 is not finite"},
      {"too few values", tree + motion + "0 0 0 0\n0 0 0\n", ":16: frame 2 has 3 values, expected 4"},
      {"too many values", tree + motion + "0 0 0 0 0\n", ":15: frame 1 has more than 4 values"},
      {"fewer frames than declared", tree + motion + "0 0 0 0\n", "'Frames: 2' but the file holds 1 frame lines"},
      {"more frames than declared", tree + motion + "0 0 0 0\n0 0 0 0\n0 0 0 0\n", ":17: more frame lines than 'Frames: 2'"},
      {"huge Frames count", tree + "MOTION\nFrames: 9000000000000000000\nFrame Time: 0.1\n0 0 0 0\n",
       "'Frames: 9000000000000000000' but the file holds 1"},
      {"negative Frames", tree + "MOTION\nFrames: -3\nFrame Time: 0.1\n", ":13: expected 'Frames: N' with N a non-negative"},
      {"zero Frame Time", tree + "MOTION\nFrames: 1\nFrame Time: 0\n0 0 0 0\n", ":14: Frame Time must be a finite number"},
      {"negative Frame Time", tree + "MOTION\nFrames: 1\nFrame Time: -0.1\n0 0 0 0\n", ":14: Frame Time must be"},
      {"missing Frame Time", tree + "MOTION\nFrames: 1\n0 0 0 0\n", ":14: expected 'Frame Time: seconds'"},
      {"unclosed joint", head + "JOINT B\n{\nOFFSET 0 1 0\n", "unexpected end of file: expected '}' closing 'B'"},
      {"MOTION inside a joint", head + "JOINT B\n{\nOFFSET 0 1 0\n}\n" + motion, ":10: unbalanced braces: MOTION while 'A'"},
      {"extra closing brace", tree + "}\n" + motion, ":12: unbalanced braces: '}' closes no joint"},
      {"no HIERARCHY", "ROOT A\n", ":1: expected HIERARCHY, got 'ROOT'"},
      {"missing OFFSET", head + "JOINT B\n{\nCHANNELS 1 Zrotation\n}\n}\n" + motion, ":9: 'B' has no OFFSET"},
      {"no channels at all", "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\n}\n" + motion, "declares no channels"},
      {"joint inside End Site", head + "End Site\n{\nJOINT C\n", ":8: an End Site cannot have children"},
      {"duplicate channel", "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 2 Xrotation Xrotation\n}\n" + motion,
       ":5: 'A' lists channel 'Xrotation' twice"},
      {"duplicate joint name", head + "JOINT A\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n",
       ":6: joint name 'A' appears twice"},
  };
  for (const Malformed& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      read_text(c.text);
      ADD_FAILURE() << "expected io::Error";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_data);
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("test.bvh:", 0), 0u) << m;
      EXPECT_NE(m.find(c.expect), std::string::npos) << m;
    }
  }
}

TEST(BvhReader, ParsesHierarchiesThousandsOfJointsDeepWithoutRecursion) {
  // 20000 nested joints would overflow a recursive parser's stack under AddressSanitizer
  constexpr int kDepth = 20000;
  std::string text = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
  for (int j = 1; j < kDepth; ++j) text += "JOINT J" + std::to_string(j) + "\n{\nOFFSET 0 1 0\n";
  std::string closing;
  for (int j = 0; j < kDepth; ++j) closing += "}\n";
  const BvhClip clip = read_text(text + closing + "\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n");
  ASSERT_EQ(clip.skeleton.joint_parent.size(), static_cast<std::size_t>(kDepth));
  EXPECT_EQ(clip.skeleton.joint_parent.back(), kDepth - 2);
  // truncated: a clear error, not a crash
  try {
    read_text(text);
    ADD_FAILURE() << "expected io::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("expected '}' closing 'J19999'"), std::string::npos);
  }
}

TEST(BvhReader, MissingFileIsMissingInput) {
  try {
    read_bvh("/nonexistent/walk.bvh", centimeters());
    FAIL() << "expected io::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::missing_input);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/walk.bvh"), std::string::npos);
  }
}

}  // namespace
}  // namespace declash::io
