#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace real::tool {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

/// A small RGB raster for the pictures. Pixel (i, j) covers [i, i+1) x [j, j+1) with j growing
/// downwards; shapes take pixel coordinates as doubles and are anti-aliased (coverage of each
/// pixel centre's neighbourhood, blended), except fillRect() and text, which are crisp.
class Canvas {
 public:
  /// Throws real::Error unless 0 < width, height <= 16384.
  Canvas(int width, int height, Rgb background);

  int width() const { return width_; }
  int height() const { return height_; }
  /// Pixel colour; throws real::Error outside the canvas.
  Rgb at(int x, int y) const;
  /// Row-major RGB bytes, 3 per pixel.
  const std::vector<std::uint8_t>& bytes() const { return rgb_; }

  /// Sets one pixel; pixels outside the canvas are ignored (so are all shapes' parts outside).
  void set(int x, int y, Rgb c);
  /// Blends `c` over one pixel with opacity alpha in [0, 1].
  void blend(int x, int y, Rgb c, double alpha);
  /// Every pixel whose centre lies in [x0, x1) x [y0, y1).
  void fillRect(double x0, double y0, double x1, double y1, Rgb c);
  /// Outline of the rectangle, `thickness` pixels wide, inside [x0, x1) x [y0, y1).
  void rect(double x0, double y0, double x1, double y1, double thickness, Rgb c);
  /// A segment `thickness` pixels wide with round caps.
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double thickness, Rgb c);
  /// A dashed segment: `dash` pixels on, `gap` off.
  void dashedLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double thickness, Rgb c,
                  double dash = 6.0, double gap = 4.0);
  /// Consecutive segments through `points`.
  void polyline(const std::vector<Eigen::Vector2d>& points, double thickness, Rgb c);
  void disc(const Eigen::Vector2d& centre, double radius, Rgb c);
  void ring(const Eigen::Vector2d& centre, double radius, double thickness, Rgb c);

  /// Text (ASCII, stb_easy_font) with its top-left corner at (x, y), each font unit `scale`
  /// pixels. Newlines start new lines.
  void text(double x, double y, const std::string& s, double scale, Rgb c);
  /// Text rotated 90 degrees counter-clockwise (reads bottom to top) starting at (x, y), the
  /// corner that is top-left before rotation.
  void textUp(double x, double y, const std::string& s, double scale, Rgb c);
  static double textWidth(const std::string& s, double scale);
  static double textHeight(const std::string& s, double scale);

 private:
  template <typename Coverage>
  void shade(double x0, double y0, double x1, double y1, Rgb c, Coverage coverage);
  void drawText(double x, double y, const std::string& s, double scale, Rgb c, bool up);

  int width_, height_;
  std::vector<std::uint8_t> rgb_;
};

/// Writes the canvas as a PNG; throws real::Error naming the file when that fails.
void writePng(const Canvas& canvas, const std::filesystem::path& file);

}  // namespace real::tool
