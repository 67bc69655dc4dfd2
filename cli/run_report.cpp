#include "cli/run_report.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "engine/frame_stats.hpp"
#include "io/atomic_file.hpp"
#include "report/gather.hpp"
#include "report/html_page.hpp"

namespace declash::cli {

ReportTapSink::ReportTapSink(std::unique_ptr<engine::FrameSink> inner, const engine::MotionHeader& header)
    // `declash report`'s timeline length, so that both make the same page
    : inner_(std::move(inner)), builder_(header, report::GatherOptions{}.timeline_buckets) {}

void ReportTapSink::write(const engine::FrameBlock& block, std::span<const engine::FrameStats> stats) {
  inner_->write(block, stats);
  // the values Hdf5Writer stores in the six columns the report reads (io/hdf5_writer.cpp, write_stats)
  const std::size_t n = stats.size();
  io::FrameStatsBlock& c = columns_;
  c.begin = block.begin;
  c.count = static_cast<std::int64_t>(n);
  for (std::vector<float>* v : {&c.energy_before, &c.energy_after, &c.penetration_before, &c.penetration_after, &c.rotation_change})
    v->resize(n);
  c.status.resize(n);
  for (std::size_t f = 0; f < n; ++f) {
    const engine::FrameStats& s = stats[f];
    c.energy_before[f] = s.before.total;
    c.energy_after[f] = s.after.total;
    c.penetration_before[f] = s.before.penetration;
    c.penetration_after[f] = s.after.penetration;
    c.rotation_change[f] = s.rotation_change;
    c.status[f] = static_cast<std::uint8_t>(s.status);
  }
  builder_.add(c);
}

void write_run_report(const std::string& page, const std::string& stats_file, io::Hdf5Reader& input,
                      report::FramePass pass) {
  report::GatherOptions gather;
  gather.file = stats_file;
  gather.original = input.path();
  gather.original_reader = &input;
  gather.frame_pass = &pass;
  const auto started = std::chrono::steady_clock::now();
  const report::ReportModel model = report::gather_report(gather);
  const auto gathered = std::chrono::steady_clock::now();
  const std::string html = report::render_report_html(model);
  io::write_file_atomically(page, html);
  const auto written = std::chrono::steady_clock::now();
  spdlog::info("wrote {} ({} bytes)", page, html.size());
  spdlog::debug("report: {:.3f} s reading the tables and sampled frames, {:.3f} s drawing and writing the page",
                std::chrono::duration<double>(gathered - started).count(), std::chrono::duration<double>(written - gathered).count());
}

}  // namespace declash::cli
