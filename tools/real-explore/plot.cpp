#include "real-explore/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace real::tool {
namespace {

constexpr double kFont = 2.0;  // [px per font unit] of tick labels

std::string tickLabel(double v, double step) {
  char buf[32];
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

}  // namespace

const std::vector<Rgb>& palette::series() {
  static const std::vector<Rgb> colours{{0, 114, 178},  {213, 94, 0},   {0, 158, 115},
                                        {204, 121, 167}, {230, 159, 0}, {86, 180, 233},
                                        {120, 120, 120}, {0, 0, 0}};
  return colours;
}

double niceStep(double range, int target) {
  if (!(range > 0.0) || target < 1) return 1.0;
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * mag;
}

std::vector<double> ticks(double lo, double hi, int target) {
  const double step = niceStep(hi - lo, target);
  std::vector<double> t;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) t.push_back(k * step);
  return t;
}

double niceCeil(double hi, int target) {
  if (!(hi > 0.0)) return 1.0;
  const double step = niceStep(hi, target);
  return std::ceil(hi / step - 1e-9) * step;
}

void drawAxes(Canvas& c, const Axes& a, const std::string& x_label, const std::string& y_label) {
  const double xstep = niceStep(a.x1 - a.x0, 8), ystep = niceStep(a.y1 - a.y0, 5);
  const double th = Canvas::textHeight("0", kFont);
  for (double x : ticks(a.x0, a.x1, 8)) {
    const double px = a.toPixel(x, a.y0).x();
    c.line({px, a.top}, {px, a.bottom}, 1.0, palette::kGrid);
    c.line({px, a.bottom}, {px, a.bottom + 5}, 1.5, palette::kFrame);
    const std::string s = tickLabel(x, xstep);
    c.text(px - 0.5 * Canvas::textWidth(s, kFont), a.bottom + 9, s, kFont, palette::kText);
  }
  double widest = 0.0;
  for (double y : ticks(a.y0, a.y1, 5)) {
    const double py = a.toPixel(a.x0, y).y();
    c.line({a.left, py}, {a.right, py}, 1.0, palette::kGrid);
    c.line({a.left - 5, py}, {a.left, py}, 1.5, palette::kFrame);
    const std::string s = tickLabel(y, ystep);
    widest = std::max(widest, Canvas::textWidth(s, kFont));
    c.text(a.left - 9 - Canvas::textWidth(s, kFont), py - 0.5 * th, s, kFont, palette::kText);
  }
  c.rect(a.left - 1, a.top - 1, a.right + 1, a.bottom + 1, 1.5, palette::kFrame);
  c.text(0.5 * (a.left + a.right - Canvas::textWidth(x_label, kFont)), a.bottom + 16 + th + 6, x_label, kFont,
         palette::kText);
  c.textUp(a.left - 9 - widest - 10 - 2 * th, 0.5 * (a.top + a.bottom + Canvas::textWidth(y_label, kFont)),
           y_label, kFont, palette::kText);
}

double legendWidth(const std::vector<LegendEntry>& entries) {
  double w = 0.0;
  for (const auto& e : entries) w = std::max(w, Canvas::textWidth(e.label, kFont));
  return w + 60.0;
}

namespace {

/// The mark of one entry in a 28 px wide slot starting at x, centred on cy.
void drawMark(Canvas& c, const LegendEntry& e, double x, double cy) {
    const Eigen::Vector2d a(x, cy), b(x + 28, cy), m(x + 14, cy);
    switch (e.mark) {
      case LegendEntry::Mark::Line: c.line(a, b, 3.0, e.colour); break;
      case LegendEntry::Mark::Dashed: c.dashedLine(a, b, 3.0, e.colour, 6.0, 4.0); break;
      case LegendEntry::Mark::Disc: c.disc(m, 5.0, e.colour); break;
      case LegendEntry::Mark::Ring: c.ring(m, 6.0, 2.5, e.colour); break;
      case LegendEntry::Mark::Square: c.fillRect(m.x() - 7, cy - 7, m.x() + 7, cy + 7, e.colour);
        c.rect(m.x() - 7, cy - 7, m.x() + 7, cy + 7, 1.0, palette::kFrame); break;
    }
}

}  // namespace

double drawLegend(Canvas& c, double x, double y, const std::vector<LegendEntry>& entries) {
  const double row = 24.0, w = legendWidth(entries), h = row * entries.size() + 12.0;
  c.fillRect(x, y, x + w, y + h, palette::kWhite);
  c.rect(x, y, x + w, y + h, 1.0, palette::kFrame);
  const double th = Canvas::textHeight("A", kFont);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double cy = y + 6.0 + row * (i + 0.5);
    drawMark(c, entries[i], x + 10, cy);
    c.text(x + 48, cy - 0.5 * th, entries[i].label, kFont, palette::kText);
  }
  return y + h;
}

void drawLegendRow(Canvas& c, double right, double y, const std::vector<LegendEntry>& entries) {
  double width = 0.0;
  for (const auto& e : entries) width += 28 + 8 + Canvas::textWidth(e.label, kFont) + 24;
  double x = right - width + 24;
  const double th = Canvas::textHeight("A", kFont);
  for (const auto& e : entries) {
    drawMark(c, e, x, y);
    c.text(x + 36, y - 0.5 * th, e.label, kFont, palette::kText);
    x += 28 + 8 + Canvas::textWidth(e.label, kFont) + 24;
  }
}

}  // namespace real::tool
