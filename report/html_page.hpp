#pragma once
// The report as one self-contained HTML page: inline CSS and SVG, no external resource, no time stamp
// (only what /provenance records), readable without JavaScript; a tiny inline script only sorts the clip
// table. The same model gives the same bytes.

#include <string>

#include "report/report_model.hpp"

namespace declash::report {

// Section ids (the tests look for them): summary, parameters, clips, pairs, skeleton, deepest, motion,
// timelines; each clip's section is clip-<index>.
std::string render_report_html(const ReportModel& m);

}  // namespace declash::report
