#pragma once
// check / repair --report PAGE: the run's HTML report, made in the same process. The per-frame columns
// the page needs are taken from the blocks as the run writes them (a FrameSink in front of the writer),
// so that afterwards only the small tables and a few sampled frames are read back: the same page as
// `declash report OUTPUT --original INPUT`, byte for byte, without a second pass over every frame.

#include <memory>
#include <span>
#include <string>

#include "engine/pipeline/frame_io.hpp"
#include "io/hdf5_reader.hpp"
#include "report/frame_pass.hpp"

namespace declash::cli {

class ReportTapSink final : public engine::FrameSink {
 public:
  ReportTapSink(std::unique_ptr<engine::FrameSink> inner, const engine::MotionHeader& header);
  void prepare(const engine::FrameBlock& block) const override { inner_->prepare(block); }
  void write(const engine::FrameBlock& block, std::span<const engine::FrameStats> stats) override;
  void input_hashes(std::int64_t begin, std::span<const std::uint64_t> hashes) override { inner_->input_hashes(begin, hashes); }
  void finish(const engine::RunSummary& summary) override { inner_->finish(summary); }
  // after finish: the pass over every frame written
  report::FramePass take_pass() { return builder_.finish(); }

 private:
  std::unique_ptr<engine::FrameSink> inner_;
  report::FramePassBuilder builder_;
  io::FrameStatsBlock columns_;  // reused: the hot path allocates nothing once it has grown
};

// Writes the page for a run whose statistics are in stats_file (committed) and whose input the run read
// through `input` (read again for the sampled frames' poses).
void write_run_report(const std::string& page, const std::string& stats_file, io::Hdf5Reader& input,
                      report::FramePass pass);

}  // namespace declash::cli
