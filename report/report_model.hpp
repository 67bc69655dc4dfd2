#pragma once
// Everything the HTML report shows, gathered from a check or repair output (and optionally its original)
// before anything is drawn: aggregates and samples, never raw frames, so the page stays small. Built by
// gather_report (report/gather.hpp), drawn by render_report_html (report/html_page.hpp).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/frame_stats.hpp"
#include "report/envelope.hpp"

namespace declash::report {

// One headline number: its JSON summary key, a label and the value as text (and as a number for tests).
struct Headline {
  std::string key;    // e.g. "colliding_frames_before", as in the JSON summary
  std::string label;  // e.g. "colliding before"
  std::string text;   // e.g. "22,097 (11.05 %)"
  std::string value;  // the plain number as the JSON writes it, e.g. "22097"
};

struct ClipRow {
  std::string name;
  std::int64_t start = 0, frames = 0;
  float fps = 0.0f;
  std::int64_t colliding_before = 0, colliding_after = 0;
  std::array<std::int64_t, engine::kFrameStatusCount> status_count{};
  float max_penetration_before = 0.0f, max_penetration_after = 0.0f;  // m
  std::string worst_pair;  // the deepest pair of the clip's deepest frame; empty when unknown
  std::string mask;        // "clean", "repaired", "unresolved" (from /masks), or empty
  std::vector<EnvelopeBucket> before, after;  // penetration envelopes (m)
  std::vector<std::uint8_t> status_mask;      // per bucket, as report/envelope.hpp
};

// A pose drawn as a stick figure: joint positions relative to the root (root rotation removed), m.
struct Pose {
  bool present = false;
  std::vector<float> position;             // [J*3]
  std::vector<int> penetrating_pairs;      // pair indices that penetrate
  int deepest_pair = -1;                   // -1: none
  float deepest = 0.0f;                    // m
};

struct DeepFrame {
  std::int64_t frame = 0;  // global index
  int clip = -1;
  std::int64_t frame_in_clip = 0;
  float penetration_before = 0.0f, penetration_after = 0.0f;
  std::uint8_t status = 0;
  Pose before, after;
};

struct PairRow {
  std::string name;
  bool capsule = false;
  int a = 0, b = 0;
  std::int64_t frames_before = 0, frames_after = 0;
};

struct Histogram {
  double lo = 0.0, width = 1.0;               // bin k covers [lo + k width, lo + (k + 1) width)
  std::vector<std::vector<std::int64_t>> counts;  // [series][bin]
  std::vector<std::string> series;            // legend names
  std::int64_t samples = 0;
};

struct ReportModel {
  std::string file, original;       // as given
  bool repaired = false;            // a repair output (else a check --frames-out statistics file)
  std::string command;              // from /provenance
  std::vector<Headline> headline;
  std::vector<std::pair<std::string, std::string>> provenance;  // name, value, in HDF5's name order
  std::vector<std::string> notes;   // what could not be shown, and why

  // skeleton (the file's base offsets) and its rest pose, root at the origin
  std::vector<std::string> joint_name;
  std::vector<std::int32_t> joint_parent;
  std::vector<float> joint_radius;  // m
  std::vector<float> rest_position; // [J*3]
  int up_axis = 1, front_axis = 0, side_axis = 2;  // coordinate axes of the drawing planes
  float up_sign = 1.0f;
  std::vector<std::int64_t> joint_involvement;  // [J] pair-frames (before) in which joint or its bone takes part

  std::vector<ClipRow> clips;
  std::vector<PairRow> pairs;       // every tested pair, in /stats/pairs order
  std::int64_t frames = 0;
  std::int64_t colliding_before = 0;
  std::vector<DeepFrame> deepest;   // deepest frames, deepest first

  Histogram rotation_change;        // degrees, of frames the run moved, by status
  Histogram jitter_added;           // percent, per changed stretch (needs the original)
  std::int64_t jitter_stretches_total = 0;  // stretches there are (jitter_added samples some of them)
};

}  // namespace declash::report
