#include "report/html_page.hpp"

#include <cmath>

#include "engine/frame_stats.hpp"
#include "report/figures.hpp"
#include "report/text_format.hpp"

namespace declash::report {
namespace {

constexpr const char* kStyle = R"(<style>
body{font:14px/1.4 sans-serif;margin:0 auto;max-width:1100px;padding:0 16px;color:#222}
h1{font-size:22px}h2{font-size:18px;border-bottom:1px solid #ccc;margin-top:32px}h3{font-size:15px;margin:18px 0 4px}
table{border-collapse:collapse}td,th{padding:2px 8px;border-bottom:1px solid #eee;text-align:left}
td.n,th.n{text-align:right}th{cursor:pointer;background:#f4f4f4;position:sticky;top:0}
nav a{margin-right:12px}.note{color:#a33}.fig{display:block;margin:6px 0}.pose{display:inline-block;margin:0}
.t{font-size:11px;fill:#222}.ts{font-size:9px;fill:#222}.ax{stroke:#444;stroke-width:1}
.eb{fill:#d95f02;fill-opacity:.55;stroke:#d95f02;stroke-width:.6}.ea{fill:#1b9e77;fill-opacity:.7;stroke:#1b9e77;stroke-width:.6}
.grid{fill:#fafafa;stroke:#ccc}.cell{stroke:#fff;stroke-width:.5}.bone{stroke-linecap:round;stroke-opacity:.9}
.joint{stroke:#555;stroke-width:.5}.cap{stroke:#9ab;stroke-opacity:.55;stroke-linecap:round}
.cap.hit{stroke:#f66;stroke-opacity:.8}.cap.hit2{stroke:#c00;stroke-opacity:.9}
.sph{fill:#9ab;fill-opacity:.5}.sph.hit{fill:#f66;fill-opacity:.8}.sph.hit2{fill:#c00;fill-opacity:.9}
.stick{stroke:#234;stroke-width:1}.deep{display:inline-block;border:1px solid #ddd;margin:4px;padding:4px;vertical-align:top}
.deep p{margin:2px 0;font-size:12px}#clip-table td:nth-last-child(2){white-space:nowrap}.scroll{max-height:520px;overflow:auto}
</style>)";

// sorts the clip table by the clicked column: numbers by data-v, text otherwise; a second click reverses
constexpr const char* kSortScript = R"(<script>
document.querySelectorAll('table.sortable th').forEach(function(th,col){th.addEventListener('click',function(){
var body=th.closest('table').tBodies[0],rows=Array.prototype.slice.call(body.rows),up=th.dataset.dir!=='up';
th.dataset.dir=up?'up':'down';rows.sort(function(a,b){var x=a.cells[col],y=b.cells[col];
var p=x.dataset.v!==undefined?parseFloat(x.dataset.v)-parseFloat(y.dataset.v):x.textContent.localeCompare(y.textContent);
return up?p:-p;});rows.forEach(function(r){body.appendChild(r);});});});
</script>)";

std::string cell(const std::string& text) { return "<td>" + html_escape(text) + "</td>"; }
std::string number_cell(std::int64_t n) { return "<td class=\"n\" data-v=\"" + std::to_string(n) + "\">" + with_commas(n) + "</td>"; }
std::string depth_cell(float meters) {
  return "<td class=\"n\" data-v=\"" + general(static_cast<double>(meters), 9) + "\">" +
         fixed(static_cast<double>(meters) * 1000.0, 3) + "</td>";
}

void summary_section(std::string& out, const ReportModel& m) {
  out += "<section id=\"summary\"><h2>Summary</h2><table class=\"headline\"><tbody>";
  for (const Headline& h : m.headline)
    out += "<tr data-key=\"" + html_escape(h.key) + "\" data-value=\"" + html_escape(h.value) + "\"><th>" +
           html_escape(h.label) + "</th><td>" + html_escape(h.text) + "</td></tr>";
  out += "</tbody></table>";
  for (const std::string& note : m.notes) out += "<p class=\"note\">" + html_escape(note) + "</p>";
  out += "</section>";
  out += "<section id=\"parameters\"><h2>Parameters and provenance</h2>";
  if (m.provenance.empty()) out += "<p>The file records no /provenance.</p>";
  out += "<table><tbody>";
  for (const auto& [name, value] : m.provenance)
    out += "<tr data-key=\"" + html_escape(name) + "\"><th>" + html_escape(name) + "</th><td>" + html_escape(value) + "</td></tr>";
  out += "</tbody></table></section>";
}

void clip_table(std::string& out, const ReportModel& m) {
  out += "<section id=\"clips\"><h2>Clips</h2><p>" + with_commas(static_cast<std::int64_t>(m.clips.size())) +
         " clips; click a heading to sort, a name to see its timeline. Depths in mm.</p><div class=\"scroll\">"
         "<table class=\"sortable\" id=\"clip-table\"><thead><tr><th>clip</th><th class=\"n\">frames</th>"
         "<th class=\"n\">colliding before</th>";
  if (m.repaired)
    out += "<th class=\"n\">colliding after</th><th class=\"n\">repaired</th><th class=\"n\">smoothed</th>"
           "<th class=\"n\">reduced</th><th class=\"n\">unchanged</th>";
  out += "<th class=\"n\">invalid</th><th class=\"n\">deepest before (mm)</th>";
  if (m.repaired) out += "<th class=\"n\">deepest after (mm)</th>";
  out += "<th>worst pair</th><th>mask</th></tr></thead><tbody>";
  for (std::size_t k = 0; k < m.clips.size(); ++k) {
    const ClipRow& c = m.clips[k];
    out += "<tr data-clip=\"" + std::to_string(k) + "\"><td><a href=\"#clip-" + std::to_string(k) + "\">" +
           html_escape(c.name) + "</a></td>" + number_cell(c.frames) + number_cell(c.colliding_before);
    if (m.repaired)
      out += number_cell(c.colliding_after) + number_cell(c.status_count[1]) + number_cell(c.status_count[5]) +
             number_cell(c.status_count[2]) + number_cell(c.status_count[3]);
    out += number_cell(c.status_count[4]) + depth_cell(c.max_penetration_before);
    if (m.repaired) out += depth_cell(c.max_penetration_after);
    out += cell(c.worst_pair.empty() ? (c.colliding_before > 0 ? "?" : "") : c.worst_pair) + cell(c.mask) + "</tr>";
  }
  out += "</tbody></table></div></section>";
}

void pairs_section(std::string& out, const ReportModel& m) {
  out += "<section id=\"pairs\"><h2>Colliding pairs</h2><h3>Worst pairs</h3>" + worst_pairs_svg(m, 15) +
         "<h3>Pair matrix</h3><p>Frames in which each pair penetrates before repair (colour, logarithmic). Hover a cell "
         "for its count.</p>" + pair_matrix_svg(m) + "</section>";
  out += "<section id=\"skeleton\"><h2>Where on the body</h2><p>The rest pose, front and side; each joint (sphere) "
         "and bone (capsule) coloured by the pair-frames before repair in which it takes part.</p>" +
         rest_skeleton_svg(m) + "</section>";
}

void deepest_section(std::string& out, const ReportModel& m) {
  out += "<section id=\"deepest\"><h2>Deepest frames</h2><p>The " + std::to_string(m.deepest.size()) +
         " deepest frames (one per stretch of colliding frames while there are enough, then at most one per 30 "
         "frames), front and side, drawn in "
         "the root's frame (its rotation removed): capsules and spheres grey, the penetrating pairs red, the deepest "
         "of them dark red.</p>";
  if (m.deepest.empty()) out += "<p>No frame collides.</p>";
  for (std::size_t i = 0; i < m.deepest.size(); ++i) {
    const DeepFrame& d = m.deepest[i];
    const std::string clip = d.clip >= 0 ? m.clips[static_cast<std::size_t>(d.clip)].name : "(no clip)";
    const std::string pair =
        d.before.deepest_pair >= 0 ? m.pairs[static_cast<std::size_t>(d.before.deepest_pair)].name : std::string("?");
    out += "<div class=\"deep\" data-frame=\"" + std::to_string(d.frame) + "\" data-depth=\"" +
           general(static_cast<double>(d.penetration_before), 9) + "\"><p><b>#" + std::to_string(i + 1) + "</b> " +
           (d.clip >= 0 ? "<a href=\"#clip-" + std::to_string(d.clip) + "\">" + html_escape(clip) + "</a>" : html_escape(clip)) +
           ", frame " + with_commas(d.frame_in_clip) + " (global " + with_commas(d.frame) + "), " +
           engine::status_name(static_cast<engine::FrameStatus>(d.status)) + "</p><p>deepest " +
           length_text(static_cast<double>(d.penetration_before)) + " before" +
           (m.repaired ? ", " + length_text(static_cast<double>(d.penetration_after)) + " after" : std::string()) +
           "; pair " + html_escape(pair) + "</p><div>";
    const std::string where = clip + " frame " + std::to_string(d.frame_in_clip);
    out += pose_svg(m, d.before, m.front_axis, "before, front: " + where);
    out += pose_svg(m, d.before, m.side_axis, "before, side: " + where);
    if (m.repaired) {
      out += "<br>";
      out += pose_svg(m, d.after, m.front_axis, "after, front: " + where);
      out += pose_svg(m, d.after, m.side_axis, "after, side: " + where);
    }
    out += "</div><p>" + std::string(m.repaired ? "top: before; bottom: after. " : "") + "left: front; right: side</p></div>";
  }
  out += "</section>";
}

void motion_section(std::string& out, const ReportModel& m) {
  out += "<section id=\"motion\"><h2>How much the motion changed</h2>";
  if (!m.repaired) {
    out += "<p>A check changes nothing: this section is for repair outputs.</p></section>";
    return;
  }
  out += "<h3>Joint rotation change</h3><p>Per moved frame, the largest change of any joint's local rotation "
         "(/stats/frames/rotation_change), as <code>declash compare</code> measures it.</p>" +
         histogram_svg(m.rotation_change, "largest joint rotation change (degrees)", "joint rotation change per frame");
  out += "<h3>Jitter added</h3>";
  if (m.jitter_added.samples == 0 && m.jitter_stretches_total == 0 && !m.original.empty())
    out += "<p>No frame was moved.</p>";
  out += "<p>Per stretch of moved frames (with 2 frames of context on each side), the change of the mean squared "
         "second difference of world joint positions, <code>declash compare</code>'s jitter, in percent of its value "
         "before; " + with_commas(m.jitter_added.samples) + " of " + with_commas(m.jitter_stretches_total) +
         " stretches, evenly spread.</p>" +
         histogram_svg(m.jitter_added, "jitter added (% of the stretch's jitter before)", "jitter added per stretch") +
         "</section>";
}

void timelines_section(std::string& out, const ReportModel& m) {
  out += "<section id=\"timelines\"><h2>Clips, frame by frame</h2><p>Deepest penetration per frame (mm); where a "
         "clip has more frames than the plot has columns, each column shows the range (min to max) of its frames. "
         "The band under each plot marks the frames repaired, smoothed, left reduced or unchanged.</p>";
  for (std::size_t k = 0; k < m.clips.size(); ++k) {
    const ClipRow& c = m.clips[k];
    out += "<section class=\"clip\" id=\"clip-" + std::to_string(k) + "\"><h3>" + html_escape(c.name) + "</h3><p>" +
           with_commas(c.frames) + " frames from global frame " + with_commas(c.start) + "; colliding " +
           with_commas(c.colliding_before) + (m.repaired ? " before, " + with_commas(c.colliding_after) + " after" : "") +
           "; deepest " + length_text(static_cast<double>(c.max_penetration_before)) +
           (c.worst_pair.empty() ? std::string() : " (" + html_escape(c.worst_pair) + ")") + ". <a href=\"#clips\">back to the table</a></p>";
    out += timeline_svg(m, c);
    out += "</section>";
  }
  out += "</section>";
}

}  // namespace

std::string render_report_html(const ReportModel& m) {
  std::string out;
  out.reserve((std::size_t{1} << 20) + 24 * 1024 * m.clips.size());  // the timelines are most of it: ~20 KB a clip
  out += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>declash report: " + html_escape(m.file) +
         "</title>" + kStyle + "</head><body>\n";
  out += "<h1>declash report: " + html_escape(m.file) + "</h1><p>" +
         (m.repaired ? std::string("A repair output") : std::string("A check statistics file")) +
         (m.original.empty() ? std::string() : ", compared with its original " + html_escape(m.original)) + ".</p>";
  out += "<nav><a href=\"#summary\">summary</a><a href=\"#parameters\">parameters</a><a href=\"#clips\">clips</a>"
         "<a href=\"#pairs\">pairs</a><a href=\"#skeleton\">body</a><a href=\"#deepest\">deepest frames</a>"
         "<a href=\"#motion\">motion change</a><a href=\"#timelines\">timelines</a></nav>\n";
  summary_section(out, m);
  out += "\n";
  clip_table(out, m);
  out += "\n";
  pairs_section(out, m);
  out += "\n";
  deepest_section(out, m);
  out += "\n";
  motion_section(out, m);
  out += "\n";
  timelines_section(out, m);
  out += "\n";
  out += kSortScript;
  out += "</body></html>\n";
  return out;
}

}  // namespace declash::report
