#pragma once
// A robot description made loadable by Debian 12's MuJoCo 2.2.2 (the reference of tests/mujoco and the
// peer of perf/mujoco_robot_rate): today's Menagerie files use attributes it does not know. What is
// removed (meshes, visual geoms, actuators, sensors, keyframes, options) moves no body.

#include <regex>
#include <string>

namespace declash::test {

inline std::string for_mujoco_222(std::string t) {
  for (const char* pattern : {R"(<mesh\b[^>]*/>)", R"(<geom\b[^>]*\bmesh="[^"]*"[^>]*/>)", R"(<geom\b[^>]*\bclass="visual"[^>]*/>)",
                              R"(\sactuatorfrc(range|limited)="[^"]*")", R"(<flag\b[^>]*/>)", R"(<actuator>[\s\S]*?</actuator>)",
                              R"(<keyframe>[\s\S]*?</keyframe>)", R"(<option\b[^>]*/>)", R"(<option\b[^>]*>[\s\S]*?</option>)",
                              R"(<sensor>[\s\S]*?</sensor>)", R"(<position\b[^>]*/>)"})
    t = std::regex_replace(t, std::regex(pattern), "");
  // today's default (MuJoCo >= 2.3.3): a range limits its joint
  return std::regex_replace(t, std::regex(R"(<compiler\b(?![^>]*autolimits))"), R"(<compiler autolimits="true")");
}

}  // namespace declash::test
