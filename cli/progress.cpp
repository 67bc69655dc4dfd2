#include "cli/progress.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <utility>

namespace declash::cli {

std::string format_duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char text[32];
  if (s >= 3600) std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(text, sizeof text, "%lds", s);
  return text;
}

std::string format_count(double value) {
  char text[32];
  if (value >= 1e9) std::snprintf(text, sizeof text, "%.2fG", value / 1e9);
  else if (value >= 1e6) std::snprintf(text, sizeof text, "%.2fM", value / 1e6);
  else if (value >= 1e4) std::snprintf(text, sizeof text, "%.1fk", value / 1e3);
  else std::snprintf(text, sizeof text, "%.0f", value);
  return text;
}

namespace {
// a terminal redraw at most this often on updates, and at least this often from the ticker
constexpr auto kRedrawEvery = std::chrono::milliseconds(100);
constexpr auto kTickEvery = std::chrono::seconds(1);
// without a terminal: a line at each 10 %, and after this long without one
constexpr auto kLogAtLeastEvery = std::chrono::seconds(30);
}  // namespace

Progress::Progress(std::string label, bool quiet, ProgressHooks hooks)
    : hooks_(std::move(hooks)), label_(std::move(label)), quiet_(quiet),
      terminal_(hooks_.terminal < 0 ? isatty(STDERR_FILENO) != 0 : hooks_.terminal != 0) {
  start_ = now();
  if (!terminal_) last_draw_ = start_;  // the 30 s without a line count from the start
  // the ticker starts with the first update, not here: a thread starting while io's preflight forks
  // (the input is opened after this) can leave the child a held loader lock, where its first throw hangs
}

Progress::~Progress() { finish(); }

void Progress::tick() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, kTickEvery);
    if (!stop_) poll_locked(now());
  }
}

void Progress::poll() {
  if (quiet_) return;
  const std::lock_guard lock(mutex_);
  poll_locked(now());
}

void Progress::poll_locked(Clock::time_point now) {
  if (total_ <= 0) return;
  if (terminal_ ? now - last_draw_ >= kTickEvery : now - last_draw_ >= kLogAtLeastEvery) draw(now);
}

void Progress::update(std::int64_t done, std::int64_t total) {
  if (quiet_ || total <= 0) return;
  const std::lock_guard lock(mutex_);
  done_ = done;
  total_ = total;
  if (!ticker_.joinable() && !stop_ && hooks_.ticker) ticker_ = std::thread([this] { tick(); });
  advance(now());
}

void Progress::computed(std::int64_t frames) {
  if (quiet_) return;
  const std::lock_guard lock(mutex_);
  computed_ += frames;
  if (total_ > 0) advance(now());
}

void Progress::advance(Clock::time_point now) {
  const std::int64_t at = std::min(shown(), total_);
  const int decile = static_cast<int>(10.0 * static_cast<double>(at) / static_cast<double>(total_));
  const bool crossed = decile > last_decile_;
  if (crossed) last_decile_ = decile;
  if (terminal_ ? (done_ == total_ || now - last_draw_ >= kRedrawEvery) : crossed) draw(now);
}

void Progress::draw(Clock::time_point now) {
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::int64_t done = std::min(shown(), total_);
  const double fraction = static_cast<double>(done) / static_cast<double>(total_);
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const std::string left = rate > 0 ? format_duration(static_cast<double>(total_ - done) / rate) + " left" : "";
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%s [%s] %3.0f%%  %s/%s frames  %s frames/s  %s elapsed  %s ", label_.c_str(), bar.c_str(),
                 100.0 * fraction, format_count(static_cast<double>(done)).c_str(),
                 format_count(static_cast<double>(total_)).c_str(), format_count(rate).c_str(),
                 format_duration(elapsed).c_str(), left.c_str());
    std::fflush(stderr);
    drawn_ = true;
    return;
  }
  const std::string line = fmt::format("{}: {:3.0f}% ({} of {} frames, {} frames/s, {} elapsed{}{})", label_,
                                       100.0 * fraction, done, total_, format_count(rate), format_duration(elapsed),
                                       left.empty() ? "" : ", ", left);
  if (hooks_.log) hooks_.log(line);
  else spdlog::info("{}", line);
}

void Progress::finish() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (ticker_.joinable()) ticker_.join();
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace declash::cli
