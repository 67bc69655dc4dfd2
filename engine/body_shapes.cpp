#include "engine/body_shapes.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

namespace declash::engine {
namespace {

// name -> lowercase words: split at separators, at lower-to-upper and letter-digit changes, and before
// the last capital of a run of capitals followed by a lowercase letter ("LHipJoint" -> l hip joint)
std::vector<std::string> name_words(const std::string& raw) {
  std::string name = raw;
  if (const auto colon = name.rfind(':'); colon != std::string::npos) name = name.substr(colon + 1);  // mixamorig:
  std::vector<std::string> words;
  std::string word;
  auto flush = [&] {
    if (!word.empty()) words.push_back(word);
    word.clear();
  };
  for (std::size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!word.empty()) {
      const unsigned char prev = static_cast<unsigned char>(name[i - 1]);
      const bool next_lower = i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      const bool case_change = std::isupper(c) && (std::islower(prev) || (std::isupper(prev) && next_lower));
      const bool digit_change = (std::isdigit(c) != 0) != (std::isdigit(prev) != 0);
      if (case_change || digit_change) flush();
    }
    word += static_cast<char>(std::tolower(c));
  }
  flush();
  return words;
}

bool is_digits(const std::string& w) {
  return !w.empty() && std::all_of(w.begin(), w.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

// CMU's ASF bone names carry their side as a first letter: lfemur, rhumerus
const std::set<std::string> kAsfWords = {"hipjoint", "femur", "tibia", "foot", "toes", "clavicle", "humerus",
                                         "radius", "wrist", "hand", "fingers", "thumb"};

struct Words {
  std::vector<std::string> words;  // without side words, numbers and family prefixes
  bool sided = false;
  bool has(const std::string& w) const { return std::find(words.begin(), words.end(), w) != words.end(); }
  bool has_any(std::initializer_list<const char*> list) const {
    for (const char* w : list)
      if (has(w)) return true;
    return false;
  }
  std::string joined() const {
    std::string s;
    for (const auto& w : words) s += w;
    return s;
  }
};

Words classify_words(const std::string& name) {
  Words out;
  std::vector<std::string> words = name_words(name);
  // family prefixes: Character Creator's CC_Base_, 3ds Max's Bip01, Blender's DEF-, Bandai's joint_
  if (words.size() >= 2 && words[0] == "cc" && words[1] == "base") words.erase(words.begin(), words.begin() + 2);
  if (!words.empty() && (words[0] == "bip" || words[0] == "def" || words[0] == "mixamorig")) words.erase(words.begin());
  if (words.size() >= 2 && words[0] == "joint") words.erase(words.begin());
  for (std::string& w : words) {
    if (w == "l" || w == "r" || w == "left" || w == "right") {
      out.sided = true;
      continue;
    }
    if (is_digits(w)) continue;
    if (w == "bend") continue;  // Daz: lShldrBend is the upper arm itself (its Twist child is the helper)
    if (w.size() > 1 && (w[0] == 'l' || w[0] == 'r') && kAsfWords.count(w.substr(1))) {
      out.sided = true;
      w = w.substr(1);
    }
    out.words.push_back(w);
  }
  return out;
}

// what a rig as a whole calls its joints: SMPL has both collars and shoulders, and ankles beside feet
struct RigVocabulary {
  bool collar = false;   // a clavicle joint exists, so "shoulder" is the upper arm's start (SMPL)
  bool ankle = false;    // an ankle joint exists, so "foot" is the toe's start (SMPL)
};

BodySegment classify(const std::string& name, const RigVocabulary& rig) {
  // Xsens MVN names its spine by vertebra
  if (name == "L5" || name == "L3" || name == "T12" || name == "T8") return BodySegment::trunk;
  const Words w = classify_words(name);
  const std::string word = w.joined();
  if (w.words.empty()) return BodySegment::unknown;
  if (w.has_any({"end", "nub", "site", "tip", "top"})) return BodySegment::end;
  // helpers and soft tissue: structural bones riding on a real segment
  if (w.has_any({"twist", "share", "sharebone", "roll", "helper", "corrective", "breast", "belly", "butt", "ik",
                 "pole", "prop", "weapon"}))
    return BodySegment::none;
  // the face: jaw, teeth, tongue and eyes move inside the head's shape
  if (w.has_any({"jaw", "teeth", "tooth", "tongue", "eye", "eyes", "eyelid", "lid", "brow", "lip", "lips", "cheek",
                 "nose", "ear", "mouth", "facial", "face", "upperjaw", "lowerjaw"}))
    return BodySegment::none;
  // fingers: the hand's capsule stands for them
  if (w.has_any({"thumb", "index", "middle", "ring", "pinky", "little", "finger", "fingers", "carpal", "metacarpal"}))
    return BodySegment::none;
  if (w.has_any({"toe", "toes", "ball"})) return BodySegment::toe;
  if (word == "root" || word == "reference" || word == "world" || word == "master") return BodySegment::none;

  if (word == "hips" || word == "pelvis" || word == "hipjoint" || (word == "hip" && !w.sided)) return BodySegment::pelvis;
  if (word == "hip" || word == "thigh" || word == "upleg" || word == "upperleg" || word == "femur")
    return BodySegment::thigh;
  if (word == "shin" || word == "leg" || word == "lowerleg" || word == "calf" || word == "knee" || word == "tibia")
    return BodySegment::shin;
  if (word == "foot") return rig.ankle ? BodySegment::toe : BodySegment::foot;
  if (word == "ankle" || word == "metatarsals") return BodySegment::foot;
  if (w.has_any({"spine", "abdomen", "waist", "chest", "thorax", "torso"}) || word == "lowerback" ||
      word == "upperback" || word == "back" || word == "abdomenlower" || word == "abdomenupper")
    return BodySegment::trunk;
  if (w.has("neck") || word == "lowerneck" || word == "upperneck") return BodySegment::neck;
  if (word == "head") return BodySegment::head;
  if (word == "clavicle" || word == "collar") return BodySegment::clavicle;
  if (word == "shoulder") return rig.collar ? BodySegment::upper_arm : BodySegment::clavicle;
  if (word == "upperarm" || word == "uparm" || word == "arm" || word == "shldr" || word == "humerus")
    return BodySegment::upper_arm;
  if (word == "forearm" || word == "lowerarm" || word == "elbow" || word == "radius") return BodySegment::forearm;
  if (word == "hand" || word == "wrist") return BodySegment::hand;
  return BodySegment::unknown;
}

// Winter (2009), Biomechanics and Motor Control of Human Movement, 4th ed., Fig. 4.1 (after Drillis and
// Contini): segment length as a fraction of stature H
float winter_length_fraction(BodySegment s) {
  switch (s) {
    case BodySegment::upper_arm: return 0.186f;
    case BodySegment::forearm: return 0.146f;
    case BodySegment::thigh: return 0.245f;
    case BodySegment::shin: return 0.246f;
    default: return 0.0f;
  }
}

BodySegment next_segment(BodySegment s) {
  switch (s) {
    case BodySegment::upper_arm: return BodySegment::forearm;
    case BodySegment::forearm: return BodySegment::hand;
    case BodySegment::thigh: return BodySegment::shin;
    case BodySegment::shin: return BodySegment::foot;
    default: return BodySegment::unknown;
  }
}

}  // namespace

const char* body_segment_name(BodySegment s) {
  switch (s) {
    case BodySegment::unknown: return "unknown";
    case BodySegment::none: return "none";
    case BodySegment::end: return "end";
    case BodySegment::pelvis: return "pelvis";
    case BodySegment::trunk: return "trunk";
    case BodySegment::neck: return "neck";
    case BodySegment::head: return "head";
    case BodySegment::clavicle: return "clavicle";
    case BodySegment::upper_arm: return "upper_arm";
    case BodySegment::forearm: return "forearm";
    case BodySegment::hand: return "hand";
    case BodySegment::thigh: return "thigh";
    case BodySegment::shin: return "shin";
    case BodySegment::foot: return "foot";
    case BodySegment::toe: return "toe";
  }
  return "unknown";
}

// Radii at a 1.756 m stature from ANSUR II male means (Gordon et al. 2014, NATICK/TR-15/007), a limb as
// a circle of the mean of its two end circumferences (r = C / 2 pi), the trunk as half its depth so that
// arms at the sides stay clear; README, "Collision shapes", lists each source measurement.
BodySegmentRadius body_segment_radius(BodySegment s) {
  switch (s) {
    case BodySegment::pelvis: return {0.110f, 0.100f};     // half buttock depth, hip breadth
    case BodySegment::trunk: return {0.110f, 0.110f};      // half chest / waist depth
    case BodySegment::neck: return {0.060f, 0.055f};       // neck circumference 0.39 m
    case BodySegment::head: return {0.095f, 0.090f};       // head circumference 0.57 m, half head length
    case BodySegment::clavicle: return {0.050f, 0.045f};   // shoulder (deltoid) region
    case BodySegment::upper_arm: return {0.050f, 0.048f};  // biceps 0.36 m / elbow 0.27 m
    case BodySegment::forearm: return {0.040f, 0.038f};    // forearm 0.30 m / wrist 0.17 m
    case BodySegment::hand: return {0.028f, 0.030f};       // wrist 0.17 m; hand breadth 0.09 m, thickness 0.03 m
    case BodySegment::thigh: return {0.085f, 0.080f};      // thigh 0.62 m / lower thigh 0.43 m
    case BodySegment::shin: return {0.050f, 0.048f};       // calf 0.39 m / ankle 0.23 m
    case BodySegment::foot: return {0.036f, 0.035f};       // ankle 0.23 m; foot breadth 0.10 m
    case BodySegment::toe: return {0.025f, 0.025f};        // half foot breadth at the toes
    default: return {0.0f, 0.0f};
  }
}

std::vector<BodySegment> classify_body_segments(const SkeletonSpec& spec) {
  RigVocabulary rig;
  for (const std::string& name : spec.joint_name) {
    const std::string word = classify_words(name).joined();
    if (word == "collar" || word == "clavicle") rig.collar = true;
    if (word == "ankle") rig.ankle = true;
  }
  std::vector<BodySegment> out;
  out.reserve(spec.joint_name.size());
  for (const std::string& name : spec.joint_name) out.push_back(classify(name, rig));
  return out;
}

float estimate_body_height(const SkeletonSpec& spec, const std::vector<BodySegment>& segment) {
  std::vector<float> heights;
  for (std::size_t j = 1; j < spec.joint_parent.size(); ++j) {
    const BodySegment from = segment[static_cast<std::size_t>(spec.joint_parent[j])];
    if (winter_length_fraction(from) <= 0.0f || segment[j] != next_segment(from)) continue;
    const float* t = &spec.joint_offset[3 * j];
    const float length = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    if (length > 0.0f) heights.push_back(length / winter_length_fraction(from));
  }
  if (heights.empty()) return 0.0f;
  std::sort(heights.begin(), heights.end());
  const std::size_t n = heights.size();
  return n % 2 == 1 ? heights[n / 2] : 0.5f * (heights[n / 2 - 1] + heights[n / 2]);
}

}  // namespace declash::engine
