#pragma once
// Progress of a long run on stderr: a redrawn bar with frames/s and time left on a terminal (redrawn at
// least once a second, even while a slow shard computes), a log line at every 10 % and at least every
// 30 s otherwise, nothing when quiet.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace declash::cli {

// What a test replaces: the clock, whether stderr is a terminal, the ticker thread, where log lines go.
struct ProgressHooks {
  std::function<std::chrono::steady_clock::time_point()> now;  // empty: steady_clock::now
  int terminal = -1;                                           // -1: isatty(stderr); 0 or 1 forces it
  bool ticker = true;                                          // false: only poll() advances time
  std::function<void(const std::string&)> log;                 // empty: spdlog::info
};

class Progress {
 public:
  Progress(std::string label, bool quiet, ProgressHooks hooks = {});
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  // Frames done out of total; called from the pipeline's writer stage.
  void update(std::int64_t done, std::int64_t total);
  // Frames just computed (not yet written), from any worker thread: moves the bar inside a long shard.
  void computed(std::int64_t frames);
  // Stops the ticker and ends the bar line (terminal) after the last update.
  void finish();
  // What the ticker does each second: redraws a terminal bar, or logs when 30 s passed without a line.
  void poll();

 private:
  using Clock = std::chrono::steady_clock;
  void draw(Clock::time_point now);  // caller holds mutex_
  void advance(Clock::time_point now);  // draws or logs when due; caller holds mutex_
  std::int64_t shown() const { return std::max(done_, computed_); }
  void tick();                                          // the ticker thread's loop
  void poll_locked(Clock::time_point now);              // caller holds mutex_
  Clock::time_point now() const { return hooks_.now ? hooks_.now() : Clock::now(); }
  ProgressHooks hooks_;
  std::string label_;
  bool quiet_;
  bool terminal_;
  Clock::time_point start_;
  Clock::time_point last_draw_{};
  std::int64_t done_ = 0;
  std::int64_t total_ = 0;
  std::int64_t computed_ = 0;
  int last_decile_ = 0;  // no line for 0 %
  bool drawn_ = false;
  bool stop_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread ticker_;
};

// "1h02m", "3m05s", "12s"
std::string format_duration(double seconds);
// "12.3k", "4.56M"
std::string format_count(double value);

}  // namespace declash::cli
