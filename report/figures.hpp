#pragma once
// The report's figures as SVG text, each with axes, units and a legend: per-clip penetration timelines,
// worst pairs, the pair matrix, the rest-pose skeleton, stick figures of single poses and histograms.

#include <string>

#include "report/report_model.hpp"

namespace declash::report {

// Penetration depth (mm) over a clip's frames, before and after as min/max envelopes, with the statuses
// of each column (repaired, smoothed, reduced or unchanged, invalid) marked in a band under the plot.
std::string timeline_svg(const ReportModel& m, const ClipRow& clip);

// The pairs colliding in most frames, before (and after) as horizontal bars.
std::string worst_pairs_svg(const ReportModel& m, int count);

// Joint x joint matrix of frames colliding before: sphere pairs below the diagonal, capsule pairs (bones
// named by their child joint) above it, on a logarithmic colour scale. Only joints in some pair are shown.
std::string pair_matrix_svg(const ReportModel& m);

// The rest pose, front and side, each bone and joint coloured by the pair-frames it takes part in.
std::string rest_skeleton_svg(const ReportModel& m);

// One pose in one view (horizontal axis = m.front_axis or m.side_axis): capsules and spheres, the
// penetrating pairs in red, the deepest of them darkest.
std::string pose_svg(const ReportModel& m, const Pose& pose, int horizontal_axis, const std::string& label);

// Stacked histogram of h's series; x_title carries the unit.
std::string histogram_svg(const Histogram& h, const std::string& x_title, const std::string& label);

}  // namespace declash::report
