// The progress reporter without a terminal (cli/progress.cpp), on an injected clock: a line at every
// 10 % and, between them, at least every 30 s; nothing more. No sleeping: time is the test's own.

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "cli/progress.hpp"

namespace declash::cli {
namespace {

using namespace std::chrono_literals;

class FakeTime {
 public:
  std::chrono::steady_clock::time_point now() const { return now_; }
  void pass(std::chrono::milliseconds d) { now_ += d; }

 private:
  std::chrono::steady_clock::time_point now_{std::chrono::hours(1000)};
};

struct Logged {
  FakeTime time;
  std::vector<std::string> lines;
  ProgressHooks hooks() {
    ProgressHooks h;
    h.now = [this] { return time.now(); };
    h.terminal = 0;
    h.ticker = false;
    h.log = [this](const std::string& line) { lines.push_back(line); };
    return h;
  }
};

TEST(Progress, WithoutATerminalLogsAtLeastEveryThirtySecondsBetweenDeciles) {
  Logged log;
  Progress progress("repair", false, log.hooks());
  progress.update(0, 1000);
  // a slow run: 1 frame a second, so no decile is crossed for 100 s; the ticker polls every second
  for (int s = 1; s <= 95; ++s) {
    log.time.pass(1s);
    progress.update(s, 1000);
    progress.poll();
  }
  // lines at 30, 60 and 90 s, none in between
  ASSERT_EQ(log.lines.size(), 3u);
  for (const std::string& line : log.lines) EXPECT_NE(line.find("repair:   "), std::string::npos) << line;
  EXPECT_NE(log.lines[0].find("30s elapsed"), std::string::npos) << log.lines[0];
  EXPECT_NE(log.lines[1].find("1m00s elapsed"), std::string::npos) << log.lines[1];
  EXPECT_NE(log.lines[2].find("1m30s elapsed"), std::string::npos) << log.lines[2];
  // crossing 10 % logs at once and restarts the 30 s
  log.time.pass(1s);
  progress.update(100, 1000);
  ASSERT_EQ(log.lines.size(), 4u);
  EXPECT_NE(log.lines[3].find(" 10% (100 of 1000 frames"), std::string::npos) << log.lines[3];
  log.time.pass(29s);
  progress.poll();
  EXPECT_EQ(log.lines.size(), 4u) << "29 s after the last line";
  log.time.pass(1s);
  progress.poll();
  EXPECT_EQ(log.lines.size(), 5u) << "30 s after the last line";
  progress.finish();
}

TEST(Progress, WithoutATerminalAFastRunLogsOncePerDecile) {
  Logged log;
  Progress progress("check", false, log.hooks());
  for (int done = 0; done <= 1000; done += 25) {
    log.time.pass(10ms);
    progress.update(done, 1000);
    progress.poll();
  }
  ASSERT_EQ(log.lines.size(), 10u);
  EXPECT_NE(log.lines.back().find("100% (1000 of 1000 frames"), std::string::npos) << log.lines.back();
}

TEST(Progress, ComputedFramesCountBeforeTheyAreWritten) {
  Logged log;
  Progress progress("repair", false, log.hooks());
  progress.update(0, 1000);
  log.time.pass(1s);
  progress.computed(300);  // a long shard still computing: 30 % done, nothing written yet
  ASSERT_EQ(log.lines.size(), 1u);
  EXPECT_NE(log.lines[0].find(" 30% (300 of 1000"), std::string::npos) << log.lines[0];
}

TEST(Progress, QuietLogsNothing) {
  Logged log;
  Progress progress("repair", true, log.hooks());
  progress.update(0, 10);
  log.time.pass(60s);
  progress.poll();
  progress.update(10, 10);
  EXPECT_TRUE(log.lines.empty());
}

}  // namespace
}  // namespace declash::cli
