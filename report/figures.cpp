#include "report/figures.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "report/svg.hpp"
#include "report/text_format.hpp"

namespace declash::report {
namespace {

constexpr double kMm = 1000.0;

std::size_t at(std::int64_t i) { return static_cast<std::size_t>(i); }

// status colours, shared with the page's CSS (report/html_page.cpp)
struct StatusBand { int status; const char* css; const char* label; };
constexpr StatusBand kBands[] = {{1, "fill:#7570b3", "repaired"}, {5, "fill:#a6cee3", "smoothed"},
                                 {2, "fill:#e7298a", "reduced"},  {3, "fill:#e7298a", "unchanged"},
                                 {4, "fill:#666", "invalid"}};

// a legend entry: a swatch and its text, left to right from x; returns the next x
double legend(Svg& svg, double x, double y, const std::string& style, const std::string& text) {
  svg.rect(x, y - 9, 12, 10, style);
  svg.text(x + 16, y, text);
  return x + 24 + 6.5 * static_cast<double>(text.size());
}

// the closed outline of an envelope: the max edge left to right, the min edge back
std::string envelope_path(const std::vector<EnvelopeBucket>& e, const Scale& x, const Scale& y) {
  std::string d;
  d.reserve(e.size() * 40 + 1);  // appended in place: no temporary strings per bucket
  for (std::size_t b = 0; b < e.size(); ++b) {
    const double x0 = x(static_cast<double>(e[b].first)), x1 = x(static_cast<double>(e[b].end));
    const double v = y(static_cast<double>(e[b].max) * kMm);
    ((d += (b == 0 ? 'M' : 'L')) += px(x0)) += ' ';
    ((d += px(v)) += 'H') += px(x1);
  }
  for (std::size_t b = e.size(); b-- > 0;) {
    const double x0 = x(static_cast<double>(e[b].first)), x1 = x(static_cast<double>(e[b].end));
    ((d += 'L') += px(x1)) += ' ';
    ((d += px(y(static_cast<double>(e[b].min) * kMm))) += 'H') += px(x0);
  }
  return d += 'Z';
}

// a colour from white (0) to dark red (1)
std::string heat(double share) {
  const double s = std::clamp(share, 0.0, 1.0);
  const int r = static_cast<int>(std::lround(255.0 - 75.0 * s));
  const int g = static_cast<int>(std::lround(245.0 - 225.0 * s));
  const int b = static_cast<int>(std::lround(235.0 - 205.0 * s));
  char text[16];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", r, g, b);
  return text;
}

// log-scaled share of a count against the largest: 1 -> small but visible, largest -> 1
double log_share(std::int64_t n, std::int64_t largest) {
  if (n <= 0 || largest <= 0) return 0.0;
  return 0.15 + 0.85 * std::log1p(static_cast<double>(n)) / std::log1p(static_cast<double>(largest));
}

// the projection of a pose onto one drawing plane, fitted into a box
struct View {
  int h = 0, v = 1;
  float up = 1.0f;
  double scale = 1, cx = 0, cy = 0;
  double x(const std::vector<float>& p, std::size_t j) const { return cx + scale * static_cast<double>(p[3 * j + at(h)]); }
  double y(const std::vector<float>& p, std::size_t j) const {
    return cy - scale * static_cast<double>(up * p[3 * j + at(v)]);
  }
};

// fits the rest pose's extent (with radii) into w x h at (x0, y0): every pose of the body then fits too,
// roughly, and poses of one body share a scale
View fit_view(const ReportModel& m, int horizontal, double x0, double y0, double w, double h) {
  View view;
  view.h = horizontal;
  view.v = m.up_axis;
  view.up = m.up_sign;
  double lo_h = 0, hi_h = 0, lo_v = 0, hi_v = 0;
  const double margin = m.joint_radius.empty() ? 0.0 : static_cast<double>(*std::max_element(m.joint_radius.begin(), m.joint_radius.end()));
  // both views share the wider of the two horizontal extents, so front and side have one scale
  for (std::size_t j = 0; j < m.joint_name.size(); ++j)
    for (const int axis : {m.front_axis, m.side_axis}) {
      const double a = static_cast<double>(m.rest_position[3 * j + at(axis)]);
      lo_h = std::min(lo_h, a), hi_h = std::max(hi_h, a);
    }
  lo_h = std::min(lo_h, -hi_h), hi_h = std::max(hi_h, -lo_h);  // centred on the root
  for (std::size_t j = 0; j < m.joint_name.size(); ++j) {
    const double a = static_cast<double>(m.rest_position[3 * j + at(horizontal)]);
    const double b = static_cast<double>(m.up_sign * m.rest_position[3 * j + at(m.up_axis)]);
    lo_h = std::min(lo_h, a), hi_h = std::max(hi_h, a), lo_v = std::min(lo_v, b), hi_v = std::max(hi_v, b);
  }
  // room for arms and legs that leave the rest pose's extent
  const double reach = 0.25 * std::max(hi_v - lo_v, 1e-3) + margin;
  lo_h -= reach, hi_h += reach, lo_v -= margin, hi_v += margin + 0.1 * reach;
  view.scale = std::min(w / std::max(hi_h - lo_h, 1e-6), h / std::max(hi_v - lo_v, 1e-6));
  view.cx = x0 + w / 2 - view.scale * (lo_h + hi_h) / 2;
  view.cy = y0 + h / 2 + view.scale * (lo_v + hi_v) / 2;
  return view;
}

}  // namespace

std::string timeline_svg(const ReportModel& m, const ClipRow& c) {
  const double width = 640, height = 200, left = 64, right = 12, top = 12, plot_h = 110;
  Svg svg(width, height, "penetration depth over the frames of clip " + c.name);
  double deepest = static_cast<double>(std::max(c.max_penetration_before, c.max_penetration_after)) * kMm;
  deepest = deepest > 0 ? deepest * 1.05 : 1.0;
  const Scale x{0.0, static_cast<double>(std::max<std::int64_t>(c.frames, 1)), left, width - right};
  const Scale y{0.0, deepest, top + plot_h, top};
  if (!c.before.empty()) svg.path(envelope_path(c.before, x, y), "class=\"eb\"");
  if (!c.after.empty()) svg.path(envelope_path(c.after, x, y), "class=\"ea\"");
  // the statuses under the plot, one row per kind
  const double band_y = top + plot_h + 4;
  const std::int64_t buckets = static_cast<std::int64_t>(c.status_mask.size());
  for (const StatusBand& band : kBands) {
    for (std::int64_t b = 0; b < buckets;) {
      if (!(c.status_mask[at(b)] & (1u << band.status))) { ++b; continue; }
      std::int64_t e = b;
      while (e < buckets && (c.status_mask[at(e)] & (1u << band.status))) ++e;
      const double x0 = x(static_cast<double>(b * c.frames / buckets)), x1 = x(static_cast<double>(e * c.frames / buckets));
      svg.rect(x0, band_y, std::max(x1 - x0, 0.8), 6, std::string("style=\"") + band.css + "\"");
      b = e;
    }
  }
  y_axis(svg, y, left, "depth (mm)", 3);
  x_axis(svg, x, band_y + 8, "frame in clip (" + fixed(static_cast<double>(c.fps), 0) + " fps)", 6);
  double lx = left;
  const double ly = height - 4;
  lx = legend(svg, lx, ly, "class=\"eb\"", "before");
  if (m.repaired) lx = legend(svg, lx, ly, "class=\"ea\"", "after");
  lx = legend(svg, lx, ly, "style=\"fill:#7570b3\"", "repaired");
  lx = legend(svg, lx, ly, "style=\"fill:#a6cee3\"", "smoothed");
  (void)legend(svg, lx, ly, "style=\"fill:#e7298a\"", "reduced/unchanged");
  return svg.str();
}

std::string worst_pairs_svg(const ReportModel& m, int count) {
  std::vector<std::size_t> order(m.pairs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return m.pairs[a].frames_before > m.pairs[b].frames_before; });
  while (!order.empty() && m.pairs[order.back()].frames_before == 0) order.pop_back();
  if (order.size() > static_cast<std::size_t>(count)) order.resize(static_cast<std::size_t>(count));
  const double left = 260, width = 720, row = 22, top = 10;
  const double height = top + row * static_cast<double>(std::max<std::size_t>(order.size(), 1)) + 60;
  Svg svg(width, height, "frames in which each of the worst pairs collides");
  if (order.empty()) {
    svg.text(left, top + 16, "no pair collides in any frame");
    return svg.str();
  }
  const Scale x{0.0, static_cast<double>(m.pairs[order[0]].frames_before) * 1.08, left, width - 20};
  for (std::size_t i = 0; i < order.size(); ++i) {
    const PairRow& p = m.pairs[order[i]];
    const double y0 = top + row * static_cast<double>(i);
    svg.text(left - 6, y0 + 14, p.name, "end");
    const std::string title = p.name + ": " + with_commas(p.frames_before) + " frames before" +
                              (m.repaired ? ", " + with_commas(p.frames_after) + " after" : "");
    svg.raw("<g class=\"pairbar\" data-pair=\"" + html_escape(p.name) + "\" data-before=\"" + std::to_string(p.frames_before) +
            "\" data-after=\"" + std::to_string(p.frames_after) + "\">");
    svg.rect(left, y0 + 3, x(static_cast<double>(p.frames_before)) - left, m.repaired ? 8 : 14, "class=\"eb\"", title);
    if (m.repaired) svg.rect(left, y0 + 11, x(static_cast<double>(p.frames_after)) - left, 8, "class=\"ea\"", title);
    svg.raw("</g>");
    svg.text(x(static_cast<double>(p.frames_before)) + 4, y0 + 12, with_commas(p.frames_before));
  }
  const double axis_y = top + row * static_cast<double>(order.size()) + 4;
  x_axis(svg, x, axis_y, "frames in which the pair penetrates", 5);
  double lx = left;
  lx = legend(svg, lx, height - 4, "class=\"eb\"", "before repair");
  if (m.repaired) (void)legend(svg, lx, height - 4, "class=\"ea\"", "after repair");
  return svg.str();
}

std::string pair_matrix_svg(const ReportModel& m) {
  const std::size_t joints = m.joint_name.size();
  std::vector<int> shown;  // joints in a pair that collides
  std::vector<int> index(joints, -1);
  std::int64_t largest = 0;
  for (const PairRow& p : m.pairs)
    if (p.frames_before > 0) {
      index[at(p.a)] = index[at(p.b)] = 0;
      largest = std::max(largest, p.frames_before);
    }
  for (std::size_t j = 0; j < joints; ++j)
    if (index[j] == 0) {
      index[j] = static_cast<int>(shown.size());
      shown.push_back(static_cast<int>(j));
    }
  const double label = 130, cell = shown.empty() ? 14 : std::clamp(560.0 / static_cast<double>(shown.size()), 6.0, 22.0);
  const double grid = cell * static_cast<double>(shown.size());
  const double width = label + grid + 170, height = label + grid + 20;
  Svg svg(width, std::max(height, 120.0), "frames colliding before repair, per joint pair");
  if (shown.empty()) {
    svg.text(10, 20, "no pair collides in any frame");
    return svg.str();
  }
  for (std::size_t r = 0; r < shown.size(); ++r) {
    const std::string& name = m.joint_name[at(shown[r])];
    svg.text(label - 4, label + cell * (static_cast<double>(r) + 0.5) + 4, name, "end", "ts");
    svg.raw("<text class=\"ts\" transform=\"translate(" + px(label + cell * (static_cast<double>(r) + 0.5) + 4) + "," +
            px(label - 4) + ") rotate(-90)\">" + html_escape(name) + "</text>");
  }
  svg.rect(label, label, grid, grid, "class=\"grid\"");
  svg.line(label, label, label + grid, label + grid, "ax");
  for (const PairRow& p : m.pairs) {
    if (p.frames_before <= 0) continue;
    // spheres below the diagonal (row > column), capsules above
    int r = index[at(p.a)], c = index[at(p.b)];
    if ((r < c) != p.capsule) std::swap(r, c);
    svg.rect(label + cell * c, label + cell * r, cell, cell,
             "fill=\"" + heat(log_share(p.frames_before, largest)) + "\" class=\"cell\" data-pair=\"" + html_escape(p.name) +
                 "\" data-frames=\"" + std::to_string(p.frames_before) + "\"",
             (p.capsule ? "capsules " : "spheres ") + p.name + ": " + with_commas(p.frames_before) + " frames");
  }
  // legend: the colour scale, and which triangle holds what
  const double lx = label + grid + 20;
  svg.text(lx, label + 10, "frames colliding");
  for (int i = 0; i < 5; ++i) {
    const auto n = static_cast<std::int64_t>(std::llround(std::pow(static_cast<double>(largest), i / 4.0)));
    svg.rect(lx, label + 18 + 18 * i, 14, 14, "fill=\"" + heat(log_share(n, largest)) + "\" class=\"cell\"");
    svg.text(lx + 20, label + 29 + 18 * i, with_commas(n));
  }
  svg.text(lx, label + 124, "below diagonal: joint spheres", "start", "ts");
  svg.text(lx, label + 138, "above: bone capsules", "start", "ts");
  svg.text(lx, label + 152, "(a bone named by its child joint)", "start", "ts");
  return svg.str();
}

std::string rest_skeleton_svg(const ReportModel& m) {
  const double panel = 300, height = 360;
  Svg svg(2 * panel + 160, height, "the rest pose, each bone and joint coloured by how often it collides");
  std::int64_t largest = 0;
  for (const std::int64_t n : m.joint_involvement) largest = std::max(largest, n);
  const int axes[2] = {m.front_axis, m.side_axis};
  const char* names[2] = {"front", "side"};
  for (int v = 0; v < 2; ++v) {
    const View view = fit_view(m, axes[v], panel * v + 10, 24, panel - 20, height - 40);
    svg.text(panel * v + panel / 2, 16, names[v], "middle");
    const std::vector<float>& p = m.rest_position;
    for (std::size_t j = 1; j < m.joint_name.size(); ++j) {
      const auto parent = at(m.joint_parent[j]);
      const double width = std::max(2.0, 2.0 * view.scale * static_cast<double>(m.joint_radius[parent]));
      svg.raw("<line x1=\"" + px(view.x(p, parent)) + "\" y1=\"" + px(view.y(p, parent)) + "\" x2=\"" + px(view.x(p, j)) +
              "\" y2=\"" + px(view.y(p, j)) + "\" class=\"bone\" stroke=\"" + heat(log_share(m.joint_involvement[j], largest)) +
              "\" stroke-width=\"" + px(width) + "\"><title>" + html_escape(m.joint_name[parent] + "-" + m.joint_name[j]) + ": " +
              with_commas(m.joint_involvement[j]) + " pair-frames</title></line>");
    }
    for (std::size_t j = 0; j < m.joint_name.size(); ++j)
      svg.circle(view.x(p, j), view.y(p, j), std::max(1.5, view.scale * static_cast<double>(m.joint_radius[j])),
                 "fill=\"" + heat(log_share(m.joint_involvement[j], largest)) + "\" class=\"joint\"",
                 m.joint_name[j] + ": " + with_commas(m.joint_involvement[j]) + " pair-frames");
  }
  const double lx = 2 * panel + 10;
  svg.text(lx, 40, "pair-frames before repair");
  svg.text(lx, 54, "(a joint, or its bone,", "start", "ts");
  svg.text(lx, 66, "in a colliding pair)", "start", "ts");
  for (int i = 0; i < 5; ++i) {
    const auto n = largest == 0 ? 0 : static_cast<std::int64_t>(std::llround(std::pow(static_cast<double>(largest), i / 4.0)));
    svg.rect(lx, 78 + 18 * i, 14, 14, "fill=\"" + heat(log_share(n, largest)) + "\" class=\"cell\"");
    svg.text(lx + 20, 89 + 18 * i, with_commas(n));
  }
  svg.rect(lx, 78 + 18 * 5, 14, 14, "fill=\"" + heat(0) + "\" class=\"cell\"");
  svg.text(lx + 20, 89 + 18 * 5, "none");
  return svg.str();
}

std::string pose_svg(const ReportModel& m, const Pose& pose, int horizontal_axis, const std::string& label) {
  const double w = 170, h = 210;
  Svg svg(w, h, label, "fig pose");
  if (!pose.present) {
    svg.text(w / 2, h / 2, "not available", "middle", "ts");
    return svg.str();
  }
  const View view = fit_view(m, horizontal_axis, 4, 4, w - 8, h - 8);
  const std::vector<float>& p = pose.position;
  const std::size_t joints = m.joint_name.size();
  // which joints and bones the penetrating pairs involve (2: the deepest pair)
  std::vector<int> joint_hit(joints, 0), bone_hit(joints, 0);
  for (const int k : pose.penetrating_pairs) {
    const PairRow& pair = m.pairs[at(k)];
    std::vector<int>& hit = pair.capsule ? bone_hit : joint_hit;
    const int level = k == pose.deepest_pair ? 2 : 1;
    hit[at(pair.a)] = std::max(hit[at(pair.a)], level);
    hit[at(pair.b)] = std::max(hit[at(pair.b)], level);
  }
  static const char* kBone[] = {"cap", "cap hit", "cap hit2"};
  static const char* kJoint[] = {"sph", "sph hit", "sph hit2"};
  for (std::size_t j = 1; j < joints; ++j) {
    const auto parent = at(m.joint_parent[j]);
    // a capsule seen from any side is a stroke of its diameter with round caps
    const double width = std::max(1.0, 2.0 * view.scale * static_cast<double>(m.joint_radius[parent]));
    svg.raw("<line x1=\"" + px(view.x(p, parent)) + "\" y1=\"" + px(view.y(p, parent)) + "\" x2=\"" + px(view.x(p, j)) +
            "\" y2=\"" + px(view.y(p, j)) + "\" class=\"" + kBone[bone_hit[j]] + "\" stroke-width=\"" + px(width) + "\"/>");
  }
  for (std::size_t j = 0; j < joints; ++j)
    svg.circle(view.x(p, j), view.y(p, j), std::max(0.8, view.scale * static_cast<double>(m.joint_radius[j])),
               std::string("class=\"") + kJoint[joint_hit[j]] + "\"");
  for (std::size_t j = 1; j < joints; ++j) {
    const auto parent = at(m.joint_parent[j]);
    svg.line(view.x(p, parent), view.y(p, parent), view.x(p, j), view.y(p, j), "stick");
  }
  return svg.str();
}

std::string histogram_svg(const Histogram& hist, const std::string& x_title, const std::string& label) {
  const double width = 640, height = 230, left = 64, right = 12, top = 12, plot_h = 140;
  Svg svg(width, height, label);
  const auto bins = hist.counts.empty() ? std::size_t{0} : hist.counts[0].size();
  std::int64_t tallest = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    std::int64_t sum = 0;
    for (const auto& series : hist.counts) sum += series[b];
    tallest = std::max(tallest, sum);
  }
  if (bins == 0 || hist.samples == 0) {
    svg.text(left, top + 20, "nothing to show");
    return svg.str();
  }
  const double hi = hist.lo + hist.width * static_cast<double>(bins);
  const Scale x{hist.lo, hi, left, width - right};
  const Scale y{0.0, static_cast<double>(tallest) * 1.05, top + plot_h, top};
  static const char* kSeries[] = {"fill:#7570b3", "fill:#a6cee3", "fill:#e7298a"};
  for (std::size_t b = 0; b < bins; ++b) {
    std::int64_t below = 0;
    const double x0 = x(hist.lo + hist.width * static_cast<double>(b)), x1 = x(hist.lo + hist.width * static_cast<double>(b + 1));
    for (std::size_t s = 0; s < hist.counts.size(); ++s) {
      const std::int64_t n = hist.counts[s][b];
      if (n == 0) continue;
      const double y0 = y(static_cast<double>(below + n)), y1 = y(static_cast<double>(below));
      svg.rect(x0, y0, std::max(x1 - x0 - 0.5, 0.5), y1 - y0, std::string("style=\"") + kSeries[s % 3] + "\"",
               hist.series[s] + ": " + with_commas(n) + " in [" + general(hist.lo + hist.width * static_cast<double>(b)) +
                   ", " + general(hist.lo + hist.width * static_cast<double>(b + 1)) + ")");
      below += n;
    }
  }
  y_axis(svg, y, left, "count", 4);
  x_axis(svg, x, top + plot_h, x_title, 8);
  double lx = left;
  for (std::size_t s = 0; s < hist.series.size(); ++s)
    lx = legend(svg, lx, height - 4, std::string("style=\"") + kSeries[s % 3] + "\"", hist.series[s]);
  return svg.str();
}

}  // namespace declash::report
