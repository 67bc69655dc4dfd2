#pragma once
// Progress of a long run on stderr: a redrawn bar with frames/s and time left on a terminal, a log line
// every 10 % otherwise, nothing when quiet.

#include <chrono>
#include <cstdint>
#include <string>

namespace declash::cli {

class Progress {
 public:
  Progress(std::string label, bool quiet);
  // Frames done out of total; called from the pipeline's writer stage (one thread at a time).
  void update(std::int64_t done, std::int64_t total);
  // Ends the bar line (terminal) after the last update.
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  bool quiet_;
  bool terminal_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_draw_{};
  int last_decile_ = -1;
  bool drawn_ = false;
};

// "1h02m", "3m05s", "12s"
std::string format_duration(double seconds);
// "12.3k", "4.56M"
std::string format_count(double value);

}  // namespace declash::cli
