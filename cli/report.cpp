#include "cli/report.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "cli/output_paths.hpp"
#include "cli/number_text.hpp"
#include "cli/progress.hpp"
#include "engine/methods/registry.hpp"
#include "io/atomic_file.hpp"
#include "io/error.hpp"

namespace declash::cli {
namespace {

constexpr int kWorstPairs = 8;

double share(std::int64_t part, std::int64_t whole) {
  return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : 0.0;
}

std::string with_commas(std::int64_t value) {
  std::string digits = std::to_string(value < 0 ? -value : value);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(static_cast<std::size_t>(i), ",");
  return value < 0 ? "-" + digits : digits;
}

std::string length_text(double meters) {
  char text[32];
  if (meters == 0.0) return "0";
  if (meters >= 0.01) std::snprintf(text, sizeof text, "%.2f cm", meters * 100.0);
  else if (meters >= 1e-5) std::snprintf(text, sizeof text, "%.3f mm", meters * 1000.0);
  else std::snprintf(text, sizeof text, "%.3g um", meters * 1e6);
  return text;
}

// pair indices sorted by frames colliding before, most first; ties by index, so the order is stable
std::vector<std::size_t> worst_pairs(const engine::RunSummary& s) {
  std::vector<std::size_t> order(s.pairs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return s.pairs[a].frames_before > s.pairs[b].frames_before; });
  while (!order.empty() && s.pairs[order.back()].frames_before == 0) order.pop_back();
  if (order.size() > kWorstPairs) order.resize(kWorstPairs);
  return order;
}

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char code[8];
          std::snprintf(code, sizeof code, "\\u%04x", c);
          out += code;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string json_number(double value) {
  return std::isfinite(value) ? shortest_decimal(value) : "null";
}
// a float parameter as the shortest decimal that reads back to the same float (0.04, not 0.0399999991)
std::string json_number(float value) {
  return std::isfinite(value) ? shortest_decimal(value) : "null";
}

// A pair that collides in this share of the frames checked (or more) is named in a note: almost always
// it overlaps in the rest pose or has coincident joints, not a motion problem.
constexpr double kAlwaysCollidingShare = 0.95;
constexpr std::int64_t kAlwaysCollidingMinFrames = 10;

std::vector<std::size_t> always_colliding_pairs(const engine::RunSummary& s) {
  std::vector<std::size_t> found;
  const std::int64_t frames = s.total.frames - s.total.status_count[4];  // invalid frames are not checked
  if (frames < kAlwaysCollidingMinFrames) return found;
  for (std::size_t k = 0; k < s.pairs.size(); ++k)
    if (static_cast<double>(s.pairs[k].frames_before) >= kAlwaysCollidingShare * static_cast<double>(frames))
      found.push_back(k);
  return found;
}

}  // namespace

std::string format_summary_table(const engine::RunSummary& s, const ReportContext& c) {
  const engine::ClipSummary& t = s.total;
  std::ostringstream out;
  char line[256];
  auto row = [&](const char* label, const std::string& value) {
    std::snprintf(line, sizeof line, "  %-28s %s\n", label, value.c_str());
    out << line;
  };
  auto count_share = [&](std::int64_t n, std::int64_t whole) {
    char text[64];
    std::snprintf(text, sizeof text, "%s (%.2f %%)", with_commas(n).c_str(), 100.0 * share(n, whole));
    return std::string(text);
  };
  out << "declash " << c.command << ": " << c.input;
  if (!c.output.empty()) out << " -> " << c.output;
  out << "\n";
  row("frames checked", with_commas(t.frames) + " in " + count_noun(static_cast<long long>(s.clips.size()), "clip"));
  row("colliding before", count_share(t.colliding_before, t.frames));
  if (s.repaired) {
    row("method", engine::method_name(s.params.method));
    row("colliding after (E > 0)", count_share(t.colliding_after, t.frames));
    row("status", "repaired " + with_commas(t.status_count[1]) + ", reduced " + with_commas(t.status_count[2]) +
                      ", unchanged " + with_commas(t.status_count[3]) + ", smoothed " + with_commas(t.status_count[5]));
    row("within 0.1 mm / 1 mm / E = 0", count_share(t.after_within_0p1mm, t.colliding_before) + " / " +
                                           count_share(t.after_within_1mm, t.colliding_before) + " / " +
                                           count_share(t.after_zero_energy, t.colliding_before));
  }
  if (t.status_count[4] > 0) row("invalid (left untouched)", with_commas(t.status_count[4]));
  char energy[96];
  std::snprintf(energy, sizeof energy, "%.4g m^2 before", t.energy_before);
  std::string energy_text = energy;
  if (s.repaired) {
    std::snprintf(energy, sizeof energy, ", %.4g m^2 after", t.energy_after);
    energy_text += energy;
  }
  row("energy", energy_text);
  row("deepest penetration", length_text(t.max_penetration_before) + " before" +
                                 (s.repaired ? ", " + length_text(t.max_penetration_after) + " after" : ""));
  const std::int64_t pair_frames = s.broadphase.tested + s.broadphase.culled;
  if (pair_frames > 0) {
    char cull[64];
    std::snprintf(cull, sizeof cull, "%.1f %% of capsule pair-frames culled", 100.0 * share(s.broadphase.culled, pair_frames));
    row("broadphase", cull);
  }
  char timing[96];
  std::snprintf(timing, sizeof timing, "%.2f s, %s frames/s, %d threads", s.seconds,
                format_count(s.seconds > 0 ? static_cast<double>(t.frames) / s.seconds : 0.0).c_str(), s.threads);
  row("time", timing);
  const std::vector<std::size_t> worst = worst_pairs(s);
  if (!worst.empty()) {
    out << "  worst pairs (frames colliding" << (s.repaired ? " before -> after" : "") << "):\n";
    for (const std::size_t k : worst) {
      const engine::PairSummary& p = s.pairs[k];
      std::snprintf(line, sizeof line, "    %-40s %12s", p.name.c_str(), with_commas(p.frames_before).c_str());
      out << line;
      if (s.repaired) out << " -> " << with_commas(p.frames_after);
      out << "\n";
    }
  }
  const std::vector<std::size_t> always = always_colliding_pairs(s);
  if (!always.empty()) {
    out << "  note: " << count_noun(static_cast<long long>(always.size()), "pair") << " collide"
        << (always.size() == 1 ? "s" : "") << " in (nearly) every frame checked:";
    for (std::size_t i = 0; i < always.size() && i < kWorstPairs; ++i) out << (i ? ", " : " ") << s.pairs[always[i]].name;
    if (always.size() > kWorstPairs) out << ", ...";
    out << "\n        likely cause: the pair overlaps in the rest pose, or its joints coincide; ";
    if (s.params.exclude_rest_overlaps)
      out << "rest overlaps are already excluded,\n        so check the skeleton for coincident joints, or the motion holds "
             "the contact throughout (a hand on the hip):\n        --exclude-pair \"A B\" skips a pair, --shape-scale below 1 "
             "(or a smaller --rho) thins the shapes\n";
    else
      out << "--exclude-rest-overlaps\n        skips pairs that overlap in the rest pose\n";
  }
  return out.str();
}

std::string format_json_summary(const engine::RunSummary& s, const ReportContext& c) {
  const engine::ClipSummary& t = s.total;
  const engine::Params& p = s.params;
  const bool r = s.repaired;  // check's JSON carries only what a check computes
  std::ostringstream o;
  o << "{\n";
  o << "  \"command\": " << json_string(c.command) << ",\n";
  o << "  \"input\": " << json_string(c.input) << ",\n";
  o << "  \"output\": " << (c.output.empty() ? "null" : json_string(c.output)) << ",\n";
  if (r) o << "  \"method\": " << json_string(engine::method_name(p.method)) << ",\n";
  o << "  \"frames\": " << t.frames << ",\n";
  o << "  \"clips\": " << s.clips.size() << ",\n";
  o << "  \"colliding_frames_before\": " << t.colliding_before << ",\n";
  if (r) o << "  \"colliding_frames_after\": " << t.colliding_after << ",\n";
  o << "  \"clean_frames\": " << t.status_count[0] << ",\n";
  if (r) {
    o << "  \"repaired_frames\": " << t.status_count[1] << ",\n";
    o << "  \"reduced_frames\": " << t.status_count[2] << ",\n";
    o << "  \"unchanged_frames\": " << t.status_count[3] << ",\n";
  }
  o << "  \"invalid_frames\": " << t.status_count[4] << ",\n";
  if (r) {
    o << "  \"smoothed_frames\": " << t.status_count[5] << ",\n";
    o << "  \"colliding_within_0p1mm\": " << t.after_within_0p1mm << ",\n";
    o << "  \"colliding_within_1mm\": " << t.after_within_1mm << ",\n";
    o << "  \"colliding_at_zero_energy\": " << t.after_zero_energy << ",\n";
  }
  o << "  \"energy_before\": " << json_number(t.energy_before) << ",\n";
  if (r) o << "  \"energy_after\": " << json_number(t.energy_after) << ",\n";
  o << "  \"max_penetration_before\": " << json_number(t.max_penetration_before) << ",\n";
  if (r) o << "  \"max_penetration_after\": " << json_number(t.max_penetration_after) << ",\n";
  o << "  \"broadphase_tested_pair_frames\": " << s.broadphase.tested << ",\n";
  o << "  \"broadphase_culled_pair_frames\": " << s.broadphase.culled << ",\n";
  o << "  \"seconds\": " << json_number(s.seconds) << ",\n";
  o << "  \"frames_per_second\": " << json_number(s.seconds > 0 ? static_cast<double>(t.frames) / s.seconds : 0.0) << ",\n";
  o << "  \"threads\": " << s.threads << ",\n";
  char checksum[20];
  std::snprintf(checksum, sizeof checksum, "%016" PRIx64, s.input_checksum);
  o << "  \"input_checksum\": \"" << checksum << "\",\n";
  // the collision model (every command), then the repair's own parameters
  o << "  \"parameters\": {\"rho\": " << json_number(p.rho) << ", \"lambda\": " << json_number(p.lambda)
    << ", \"exclude_depth\": " << p.exclude_depth
    << ", \"exclude_rest_overlaps\": " << (p.exclude_rest_overlaps ? "true" : "false")
    << ", \"quat_norm_tolerance\": " << json_number(p.quat_norm_tolerance)
    << ", \"renormalize\": " << (p.renormalize ? "true" : "false");
  if (r) {
    o << ", \"step_size\": " << json_number(p.step_size) << ", \"steps\": " << p.steps
      << ", \"tolerance\": " << json_number(p.tolerance);
    // the method's own parameters, as the registry lists them (engine/methods/registry.cpp)
    for (const engine::MethodParam& param : engine::method_entry(p.method).params) {
      o << ", \"" << param.name << "\": ";
      if (param.real != nullptr) o << json_number(p.*param.real);
      else o << p.*param.integer;
    }
  }
  o << "},\n";
  o << "  \"worst_pairs\": [";
  const std::vector<std::size_t> worst = worst_pairs(s);
  for (std::size_t i = 0; i < worst.size(); ++i) {
    const engine::PairSummary& pair = s.pairs[worst[i]];
    o << (i ? ", " : "") << "{\"name\": " << json_string(pair.name) << ", \"frames_before\": " << pair.frames_before;
    if (r) o << ", \"frames_after\": " << pair.frames_after;
    o << "}";
  }
  o << "],\n";
  o << "  \"always_colliding_pairs\": [";
  const std::vector<std::size_t> always = always_colliding_pairs(s);
  for (std::size_t i = 0; i < always.size(); ++i) o << (i ? ", " : "") << json_string(s.pairs[always[i]].name);
  o << "],\n";
  o << "  \"rest_excluded_pairs\": [";
  for (std::size_t i = 0; i < s.rest_excluded_pairs.size(); ++i) o << (i ? ", " : "") << json_string(s.rest_excluded_pairs[i]);
  o << "]\n}\n";
  return o.str();
}

void write_json_output(const std::string& path, const std::string& text) {
  if (!is_standard_output(path)) return io::write_file_atomically(path, text);
  if (std::fputs(text.c_str(), stdout) < 0 || std::fflush(stdout) != 0)
    throw io::Error(io::ErrorKind::write_failed, "standard output: write failed");
}

}  // namespace declash::cli
