#pragma once

#include <string>
#include <vector>

#include "real-explore/canvas.hpp"

namespace real::tool {

/// A plot's data range mapped onto a pixel rectangle (y grows upwards in data).
struct Axes {
  double left = 0, top = 0, right = 1, bottom = 1;  ///< [px] plot area
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;            ///< data range

  Eigen::Vector2d toPixel(double x, double y) const {
    return {left + (x - x0) / (x1 - x0) * (right - left), bottom - (y - y0) / (y1 - y0) * (bottom - top)};
  }
};

/// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks over `range`.
double niceStep(double range, int target);
/// Tick values k * niceStep in [lo, hi].
std::vector<double> ticks(double lo, double hi, int target);
/// Rounds hi up to a whole tick step (for axis ranges that end on a labelled tick).
double niceCeil(double hi, int target);

/// Frame, light grid lines at the ticks, tick labels and axis labels.
void drawAxes(Canvas& canvas, const Axes& axes, const std::string& x_label, const std::string& y_label);

struct LegendEntry {
  enum class Mark { Line, Dashed, Disc, Ring, Square };
  std::string label;
  Rgb colour;
  Mark mark = Mark::Line;
};
/// A framed legend box with its top-left corner at (x, y); returns its bottom edge [px].
double drawLegend(Canvas& canvas, double x, double y, const std::vector<LegendEntry>& entries);
/// The entries in one row without a frame, ending at x = right, centred on y (above a plot).
void drawLegendRow(Canvas& canvas, double right, double y, const std::vector<LegendEntry>& entries);
/// Width [px] drawLegend() needs for `entries`.
double legendWidth(const std::vector<LegendEntry>& entries);

/// Colours shared by the pictures.
namespace palette {
inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kText{20, 20, 20};
inline constexpr Rgb kGrid{225, 225, 225};
inline constexpr Rgb kFrame{90, 90, 90};
/// Distinct, colour-blind-friendly line colours (Okabe-Ito order).
const std::vector<Rgb>& series();
}  // namespace palette

}  // namespace real::tool
