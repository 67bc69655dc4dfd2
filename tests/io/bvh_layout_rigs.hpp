#pragma once
// Generated BVH files of several layouts, for the source-layout round trips (io/bvh_source.hpp): rotation
// orders ZXY, XYZ, YXZ and ZYX, a 6-channel joint other than the root, End Sites, a rig whose ROOT is
// a static joint above the moving hips (promoted on import, as Bandai Namco's), CRLF line ends, values
// written with "%.4f" and with "%.6g" (exponents), angles beyond +-180 degrees.

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace declash::bvh_layouts {

struct Rig {
  std::string name;  // file name without .bvh
  std::string text;
};

// a smooth deterministic angle for frame f and channel c, degrees (some beyond 180)
inline double angle(int f, int c, double amplitude, double centre = 0.0) {
  return centre + amplitude * std::sin(0.37 * f + 1.3 * c) + 0.5 * amplitude * std::cos(0.11 * f * (c % 5 + 1));
}

inline std::string number(const char* format, double v) {
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

// frames of values: `columns` per frame, position columns listed in `positions` as (column, base)
inline std::string frames_text(int frames, int columns, const std::vector<std::pair<int, double>>& constant,
                               const std::vector<std::pair<int, double>>& moving, const char* format,
                               const char* separator, const char* newline, double centre) {
  std::string out;
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < columns; ++c) {
      double v = angle(f, c, 40.0, c % 4 == 0 ? centre : 0.0);
      for (const auto& [column, base] : constant)
        if (column == c) v = base;
      for (const auto& [column, base] : moving)
        if (column == c) v = base + 5.0 * std::sin(0.2 * f + c);
      if (c) out += separator;
      out += number(format, v);
    }
    out += newline;
  }
  return out;
}

inline std::vector<Rig> layout_rigs(int frames = 12) {
  std::vector<Rig> rigs;
  {
    // ZXY root, XYZ and YXZ joints, a 6-channel arm, End Sites, "%.4f", LF, angles around 170
    std::string h =
        "HIERARCHY\n"
        "ROOT Pelvis\n"
        "{\n"
        "  OFFSET 1.5000 90.2500 -2.0000\n"
        "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
        "  JOINT Spine\n"
        "  {\n"
        "    OFFSET 0.0000 10.5000 0.2500\n"
        "    CHANNELS 3 Xrotation Yrotation Zrotation\n"
        "    JOINT Head\n"
        "    {\n"
        "      OFFSET 0 20 0\n"
        "      CHANNELS 3 Yrotation Xrotation Zrotation\n"
        "      End Site\n"
        "      {\n"
        "        OFFSET 0 8.125 0\n"
        "      }\n"
        "    }\n"
        "    JOINT LeftArm\n"
        "    {\n"
        "      OFFSET 12 8 0\n"
        "      CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n"
        "      JOINT LeftHand\n"
        "      {\n"
        "        OFFSET 25 0 0\n"
        "        CHANNELS 3 Zrotation Yrotation Xrotation\n"
        "        End Site\n"
        "        {\n"
        "          OFFSET 8 0 0\n"
        "        }\n"
        "      }\n"
        "    }\n"
        "  }\n"
        "  JOINT RightLeg\n"
        "  {\n"
        "    OFFSET -9 -4 0\n"
        "    CHANNELS 3 Yrotation Xrotation Zrotation\n"
        "    End Site\n"
        "    {\n"
        "      OFFSET 0 -40 0\n"
        "    }\n"
        "  }\n"
        "}\n"
        "MOTION\n"
        "Frames: " + std::to_string(frames) + "\n"
        "Frame Time: 0.0333333\n";
    // columns: root 0-5, Spine 6-8, Head 9-11, LeftArm 12-17 (positions constant), LeftHand 18-20, RightLeg 21-23
    rigs.push_back({"orders_zxy_xyz_yxz", h + frames_text(frames, 24, {{12, 12.0}, {13, 8.0}, {14, 0.0}},
                                                           {{0, 1.5}, {1, 90.0}, {2, -2.0}}, "%.4f", " ", "\n", 170.0)});
  }
  {
    // a static ROOT above the moving Hips (promoted), "%.6g" with exponents, CRLF, tabs
    std::string h =
        "HIERARCHY\r\n"
        "ROOT joint_Root\r\n"
        "{\r\n"
        "\tOFFSET 0 0 0\r\n"
        "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n"
        "\tJOINT Hips\r\n"
        "\t{\r\n"
        "\t\tOFFSET 0 93.9241 -3\r\n"
        "\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n"
        "\t\tJOINT Chest\r\n"
        "\t\t{\r\n"
        "\t\t\tOFFSET 0 15.7357 5.1072e-06\r\n"
        "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n"
        "\t\t\tEnd Site\r\n"
        "\t\t\t{\r\n"
        "\t\t\t\tOFFSET 0 30 0\r\n"
        "\t\t\t}\r\n"
        "\t\t}\r\n"
        "\t\tJOINT Thigh\r\n"
        "\t\t{\r\n"
        "\t\t\tOFFSET 9.5 -2 0\r\n"
        "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n"
        "\t\t\tEnd Site\r\n"
        "\t\t\t{\r\n"
        "\t\t\t\tOFFSET 0 -42 0\r\n"
        "\t\t\t}\r\n"
        "\t\t}\r\n"
        "\t}\r\n"
        "}\r\n"
        "MOTION\r\n"
        "Frames:\t" + std::to_string(frames) + "\r\n"
        "Frame Time:\t0.008333\r\n";
    // columns: joint_Root 0-5 (static: zeros), Hips 6-11, Chest 12-14, Thigh 15-17
    rigs.push_back({"promoted_root_crlf", h + frames_text(frames, 18,
                                                           {{0, 0.0}, {1, 0.0}, {2, 0.0}, {3, 0.0}, {4, 0.0}, {5, 0.0}},
                                                           {{6, 3.0}, {7, 90.0}, {8, 1e-5}}, "%.6g", "\t", "\r\n", 0.0)});
  }
  {
    // a ROOT that is not the hip and has no position channels (ZYX), the legs hanging from the chest
    std::string h =
        "HIERARCHY\n"
        "ROOT Chest\n"
        "{\n"
        "\tOFFSET 0.0 120.0 0.0\n"
        "\tCHANNELS 3 Zrotation Yrotation Xrotation\n"
        "\tJOINT Waist\n"
        "\t{\n"
        "\t\tOFFSET 0.0 -20.0 0.0\n"
        "\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n"
        "\t\tJOINT Knee\n"
        "\t\t{\n"
        "\t\t\tOFFSET 0.0 -45.0 0.0\n"
        "\t\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
        "\t\t\tEnd Site\n"
        "\t\t\t{\n"
        "\t\t\t\tOFFSET 0.0 -45.0 0.0\n"
        "\t\t\t}\n"
        "\t\t}\n"
        "\t}\n"
        "}\n"
        "MOTION\n"
        "Frames: " + std::to_string(frames) + "\n"
        "Frame Time: 0.041667\n";
    rigs.push_back({"root_not_hip_zyx", h + frames_text(frames, 9, {}, {}, "%.6f", " ", "\n", -175.0)});
  }
  return rigs;
}

}  // namespace declash::bvh_layouts
