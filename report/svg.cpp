#include "report/svg.hpp"

#include <cmath>
#include <cstdio>

#include "report/text_format.hpp"

namespace declash::report {

std::string px(double value) {
  // the same text as the printf below, without printf (a 1 M-frame report draws about a million):
  // r = n / 10 is printed to one decimal exactly as n's digits
  const double tenths = std::round(value * 10.0);
  if (std::fabs(tenths) < 1e15) {
    auto n = static_cast<long long>(tenths);
    if (n == 0) return "0";
    char text[24];
    char* end = text + sizeof text;
    char* p = end;
    const bool negative = n < 0;
    unsigned long long u = negative ? 0ull - static_cast<unsigned long long>(n) : static_cast<unsigned long long>(n);
    const unsigned digit = static_cast<unsigned>(u % 10);
    u /= 10;
    if (digit != 0) {
      *--p = static_cast<char>('0' + digit);
      *--p = '.';
    }
    do {
      *--p = static_cast<char>('0' + u % 10);
      u /= 10;
    } while (u != 0);
    if (negative) *--p = '-';
    return std::string(p, static_cast<std::size_t>(end - p));
  }
  double r = std::round(value * 10.0) / 10.0;
  if (r == 0.0 || !std::isfinite(r)) r = 0.0;  // no "-0"; a non-finite coordinate is drawn at 0
  char text[32];
  if (r == std::floor(r)) std::snprintf(text, sizeof text, "%.0f", r);
  else std::snprintf(text, sizeof text, "%.1f", r);
  return text;
}

Svg::Svg(double width, double height, const std::string& label, const std::string& css_class)
    : width_(width), height_(height), label_(label), class_(css_class) {}

void Svg::line(double x1, double y1, double x2, double y2, const char* css_class) {
  body_ += "<line x1=\"" + px(x1) + "\" y1=\"" + px(y1) + "\" x2=\"" + px(x2) + "\" y2=\"" + px(y2) + "\" class=\"" +
           css_class + "\"/>";
}

void Svg::rect(double x, double y, double w, double h, const std::string& style, const std::string& title) {
  body_ += "<rect x=\"" + px(x) + "\" y=\"" + px(y) + "\" width=\"" + px(w) + "\" height=\"" + px(h) + "\" " + style;
  body_ += title.empty() ? "/>" : "><title>" + html_escape(title) + "</title></rect>";
}

void Svg::circle(double cx, double cy, double r, const std::string& style, const std::string& title) {
  body_ += "<circle cx=\"" + px(cx) + "\" cy=\"" + px(cy) + "\" r=\"" + px(r) + "\" " + style;
  body_ += title.empty() ? "/>" : "><title>" + html_escape(title) + "</title></circle>";
}

void Svg::text(double x, double y, const std::string& text, const char* anchor, const char* css_class) {
  body_ += "<text x=\"" + px(x) + "\" y=\"" + px(y) + "\" class=\"" + css_class + "\"";
  if (std::string(anchor) != "start") body_ += std::string(" text-anchor=\"") + anchor + "\"";
  body_ += ">" + html_escape(text) + "</text>";
}

void Svg::vertical_text(double x, double y, const std::string& text) {
  body_ += "<text class=\"t\" text-anchor=\"middle\" transform=\"translate(" + px(x) + "," + px(y) +
           ") rotate(-90)\">" + html_escape(text) + "</text>";
}

void Svg::path(const std::string& d, const std::string& style) {
  (((body_ += "<path d=\"") += d) += "\" ") += style;
  body_ += "/>";
}

std::string Svg::str() const {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"" + class_ + "\" width=\"" + px(width_) + "\" height=\"" +
         px(height_) + "\" viewBox=\"0 0 " + px(width_) + " " + px(height_) + "\" role=\"img\" aria-label=\"" +
         html_escape(label_) + "\"><title>" + html_escape(label_) + "</title>" + body_ + "</svg>";
}

std::vector<double> ticks(double lo, double hi, int count) {
  std::vector<double> out;
  if (!(hi > lo) || count < 1) return {lo};
  const double raw = (hi - lo) / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= raw) {
      step = m * power;
      break;
    }
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; k += 1.0) out.push_back(k * step + 0.0);  // + 0.0 turns -0 into 0
  return out;
}

std::string tick_text(double value) {
  if (std::fabs(value) < 1e-12) return "0";
  if (std::fabs(value) >= 1000.0 && value == std::floor(value)) return with_commas(static_cast<std::int64_t>(value));
  return general(value, 4);
}

void x_axis(Svg& svg, const Scale& x, double y, const std::string& title, int count) {
  svg.line(x.p0, y, x.p1, y, "ax");
  for (const double t : ticks(x.lo, x.hi, count)) {
    svg.line(x(t), y, x(t), y + 4, "ax");
    svg.text(x(t), y + 15, tick_text(t), "middle");
  }
  svg.text((x.p0 + x.p1) / 2, y + 30, title, "middle");
}

void y_axis(Svg& svg, const Scale& y, double x, const std::string& title, int count) {
  svg.line(x, y.p0, x, y.p1, "ax");
  for (const double t : ticks(y.lo, y.hi, count)) {
    svg.line(x - 4, y(t), x, y(t), "ax");
    svg.text(x - 6, y(t) + 4, tick_text(t), "end");
  }
  svg.vertical_text(x - 40, (y.p0 + y.p1) / 2, title);
}

}  // namespace declash::report
