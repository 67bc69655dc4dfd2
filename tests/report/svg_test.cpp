// report/svg.hpp and report/text_format.hpp: the text the page is built from (coordinates, ticks,
// escaping), hand-computed.
#include "report/svg.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "report/text_format.hpp"

namespace declash::report {
namespace {

TEST(Svg, CoordinatesHaveOneDecimalAndNoNegativeZero) {
  EXPECT_EQ(px(12.0), "12");
  EXPECT_EQ(px(12.34), "12.3");
  EXPECT_EQ(px(-0.04), "0");
  EXPECT_EQ(px(-1.26), "-1.3");
}

// px writes its digits without printf; the printf it replaced is the reference (the page's bytes must
// not change): rounded to tenths, "%.0f" for whole numbers, "%.1f" otherwise, never "-0"
std::string printf_px(double value) {
  double r = std::round(value * 10.0) / 10.0;
  if (r == 0.0 || !std::isfinite(r)) r = 0.0;
  char text[32];  // as the code it replaced: the digits of 1e300 are cut at 31
  std::snprintf(text, sizeof text, r == std::floor(r) ? "%.0f" : "%.1f", r);
  return text;
}

TEST(Svg, CoordinatesMatchPrintfDigitForDigit) {
  std::mt19937_64 rng(17);
  SCOPED_TRACE("seed 17");
  std::uniform_real_distribution<double> any(-2000.0, 2000.0);
  std::uniform_int_distribution<int> tenths(-20000, 20000);
  for (int i = 0; i < 200000; ++i) {
    const double v = i % 3 == 0 ? any(rng) : i % 3 == 1 ? tenths(rng) / 10.0 : (tenths(rng) + 0.5) / 10.0;  // ties too
    ASSERT_EQ(px(v), printf_px(v)) << v;
  }
  for (const double v : {0.0, -0.0, 0.05, -0.05, 0.04999, 99.95, -99.95, 1e14, -1e14, 3e15, 1e300, -1e300,
                         std::nan(""), HUGE_VAL, -HUGE_VAL, 1e-300})
    EXPECT_EQ(px(v), printf_px(v)) << v;
}

TEST(Svg, TicksAreRoundAndWithinTheRange) {
  EXPECT_EQ(ticks(0.0, 10.0, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(ticks(0.0, 3.2, 4), (std::vector<double>{0, 1, 2, 3}));
  EXPECT_EQ(ticks(0.0, 3.2, 3), (std::vector<double>{0, 2}));  // a step of 1.07 rounds up to 2
  EXPECT_FALSE(std::signbit(ticks(0.0, 3.2, 3)[0]));           // 0, never -0
  const std::vector<double> t = ticks(0.0, 0.047, 4);
  ASSERT_FALSE(t.empty());
  EXPECT_LE(t.back(), 0.047 + 1e-12);
  EXPECT_EQ(tick_text(2000.0), "2,000");
  EXPECT_EQ(tick_text(0.5), "0.5");
}

TEST(TextFormat, EscapesMarkupFromFiles) {
  EXPECT_EQ(html_escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
  EXPECT_EQ(with_commas(22097), "22,097");
  EXPECT_EQ(with_commas(-1234567), "-1,234,567");
  EXPECT_EQ(percent_text(1, 3), "33.33 %");
  EXPECT_EQ(percent_text(0, 0), "0.00 %");
  EXPECT_EQ(length_text(0.0322), "3.22 cm");
  EXPECT_EQ(length_text(0.000412), "0.412 mm");
}

TEST(Svg, LabelsAndTextAreEscaped) {
  Svg svg(10, 10, "clip <1>");
  svg.text(1, 2, "a&b");
  const std::string s = svg.str();
  EXPECT_NE(s.find("aria-label=\"clip &lt;1&gt;\""), std::string::npos);
  EXPECT_NE(s.find(">a&amp;b</text>"), std::string::npos);
  EXPECT_EQ(s.find("<1>"), std::string::npos);
}

}  // namespace
}  // namespace declash::report
