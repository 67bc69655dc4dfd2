#pragma once
// A minimal SVG writer for the report's figures: coordinates rounded to 0.1 px (small, deterministic
// text), styling by CSS classes defined once in the page, and linear axes with round ticks.

#include <string>
#include <vector>

namespace declash::report {

// A coordinate or length as text: at most one decimal, no trailing ".0", never "-0".
std::string px(double value);

class Svg {
 public:
  // width x height px; label is the accessible name (aria-label), also shown as a tooltip
  Svg(double width, double height, const std::string& label, const std::string& css_class = "fig");
  void line(double x1, double y1, double x2, double y2, const char* css_class);
  void rect(double x, double y, double w, double h, const std::string& style, const std::string& title = "");
  void circle(double cx, double cy, double r, const std::string& style, const std::string& title = "");
  // text is escaped; anchor: "start", "middle" or "end"
  void text(double x, double y, const std::string& text, const char* anchor = "start", const char* css_class = "t");
  void vertical_text(double x, double y, const std::string& text);  // rotated 90 degrees, for y-axis titles
  void path(const std::string& d, const std::string& style);
  void raw(const std::string& markup) { body_ += markup; }
  std::string str() const;

 private:
  double width_, height_;
  std::string label_, class_, body_;
};

// A linear map from [lo, hi] to pixels [p0, p1] (p1 < p0 for a y axis).
struct Scale {
  double lo = 0, hi = 1, p0 = 0, p1 = 1;
  double operator()(double v) const { return hi == lo ? p0 : p0 + (v - lo) * (p1 - p0) / (hi - lo); }
};

// About `count` round tick values (1, 2 or 5 times a power of ten apart) within [lo, hi].
std::vector<double> ticks(double lo, double hi, int count);
// A tick value as short text ("0.5", "20", "1,000").
std::string tick_text(double value);

// Draws an x axis at y (ticks below, title under them) and a y axis at x (ticks left, title rotated).
void x_axis(Svg& svg, const Scale& x, double y, const std::string& title, int count = 6);
void y_axis(Svg& svg, const Scale& y, double x, const std::string& title, int count = 4);

}  // namespace declash::report
