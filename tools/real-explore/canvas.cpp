#include "real-explore/canvas.hpp"

#include <algorithm>
#include <cmath>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#include <stb/stb_easy_font.h>

#include "real/core/error.hpp"

namespace real::tool {
namespace {

using Vec2 = Eigen::Vector2d;

double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

/// Opacity of a pixel whose centre is `d` outside (negative: inside) a shape's edge: a one-pixel
/// linear ramp centred on the edge.
double edgeAlpha(double d) { return std::clamp(0.5 - d, 0.0, 1.0); }

struct Quad {
  double u0, v0, u1, v1;  // font units, u right, v down
};

std::vector<Quad> fontQuads(const std::string& s) {
  std::vector<char> text(s.begin(), s.end());
  text.push_back('\0');
  std::vector<char> buffer(300 * (s.size() + 4));
  const int n = stb_easy_font_print(0.0f, 0.0f, text.data(), nullptr, buffer.data(),
                                    static_cast<int>(buffer.size()));
  struct Vertex {
    float x, y, z;
    unsigned char color[4];
  };
  const auto* v = reinterpret_cast<const Vertex*>(buffer.data());
  std::vector<Quad> quads;
  for (int q = 0; q < n; ++q) {
    const Vertex* c = v + 4 * q;  // corners in order (x0,y0) (x1,y0) (x1,y1) (x0,y1)
    quads.push_back(Quad{c[0].x, c[0].y, c[2].x, c[2].y});
  }
  return quads;
}

}  // namespace

Canvas::Canvas(int width, int height, Rgb background) : width_(width), height_(height) {
  detail::require(width > 0 && height > 0 && width <= 16384 && height <= 16384,
                  "Canvas size must lie in 1..16384, got " + std::to_string(width) + " x " +
                      std::to_string(height));
  rgb_.resize(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t i = 0; i < rgb_.size(); i += 3) {
    rgb_[i] = background.r;
    rgb_[i + 1] = background.g;
    rgb_[i + 2] = background.b;
  }
}

Rgb Canvas::at(int x, int y) const {
  detail::require(x >= 0 && y >= 0 && x < width_ && y < height_,
                  "Canvas::at(" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the canvas");
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  return Rgb{rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void Canvas::set(int x, int y, Rgb c) { blend(x, y, c, 1.0); }

void Canvas::blend(int x, int y, Rgb c, double alpha) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_ || !(alpha > 0.0)) return;
  alpha = std::min(alpha, 1.0);
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  const auto mix = [alpha](std::uint8_t dst, std::uint8_t src) {
    return static_cast<std::uint8_t>(std::lround(alpha * src + (1.0 - alpha) * dst));
  };
  rgb_[i] = mix(rgb_[i], c.r);
  rgb_[i + 1] = mix(rgb_[i + 1], c.g);
  rgb_[i + 2] = mix(rgb_[i + 2], c.b);
}

template <typename Coverage>
void Canvas::shade(double x0, double y0, double x1, double y1, Rgb c, Coverage coverage) {
  const int ix0 = std::max(0, static_cast<int>(std::floor(x0)));
  const int iy0 = std::max(0, static_cast<int>(std::floor(y0)));
  const int ix1 = std::min(width_ - 1, static_cast<int>(std::ceil(x1)));
  const int iy1 = std::min(height_ - 1, static_cast<int>(std::ceil(y1)));
  for (int y = iy0; y <= iy1; ++y) {
    for (int x = ix0; x <= ix1; ++x) blend(x, y, c, coverage(Vec2(x + 0.5, y + 0.5)));
  }
}

void Canvas::fillRect(double x0, double y0, double x1, double y1, Rgb c) {
  const int ix0 = std::max(0, static_cast<int>(std::ceil(x0 - 0.5)));
  const int iy0 = std::max(0, static_cast<int>(std::ceil(y0 - 0.5)));
  const int ix1 = std::min(width_, static_cast<int>(std::ceil(x1 - 0.5)));
  const int iy1 = std::min(height_, static_cast<int>(std::ceil(y1 - 0.5)));
  for (int y = iy0; y < iy1; ++y)
    for (int x = ix0; x < ix1; ++x) set(x, y, c);
}

void Canvas::rect(double x0, double y0, double x1, double y1, double t, Rgb c) {
  fillRect(x0, y0, x1, y0 + t, c);
  fillRect(x0, y1 - t, x1, y1, c);
  fillRect(x0, y0, x0 + t, y1, c);
  fillRect(x1 - t, y0, x1, y1, c);
}

void Canvas::line(const Vec2& a, const Vec2& b, double thickness, Rgb c) {
  const double r = 0.5 * std::max(thickness, 1.0);
  const Vec2 lo = a.cwiseMin(b).array() - r - 1.0, hi = a.cwiseMax(b).array() + r + 1.0;
  shade(lo.x(), lo.y(), hi.x(), hi.y(), c,
        [&](const Vec2& p) { return edgeAlpha(distanceToSegment(p, a, b) - r); });
}

void Canvas::dashedLine(const Vec2& a, const Vec2& b, double thickness, Rgb c, double dash, double gap) {
  const double len = (b - a).norm();
  if (len <= 0.0) return;
  const Vec2 dir = (b - a) / len;
  for (double s = 0.0; s < len; s += dash + gap) line(a + s * dir, a + std::min(s + dash, len) * dir, thickness, c);
}

void Canvas::polyline(const std::vector<Vec2>& points, double thickness, Rgb c) {
  if (points.size() == 1) disc(points[0], 0.5 * thickness, c);
  for (std::size_t i = 1; i < points.size(); ++i) line(points[i - 1], points[i], thickness, c);
}

void Canvas::disc(const Vec2& centre, double radius, Rgb c) {
  shade(centre.x() - radius - 1, centre.y() - radius - 1, centre.x() + radius + 1, centre.y() + radius + 1, c,
        [&](const Vec2& p) { return edgeAlpha((p - centre).norm() - radius); });
}

void Canvas::ring(const Vec2& centre, double radius, double thickness, Rgb c) {
  const double h = 0.5 * thickness, R = radius + h + 1;
  shade(centre.x() - R, centre.y() - R, centre.x() + R, centre.y() + R, c,
        [&](const Vec2& p) { return edgeAlpha(std::abs((p - centre).norm() - radius) - h); });
}

void Canvas::drawText(double x, double y, const std::string& s, double scale, Rgb c, bool up) {
  for (const Quad& q : fontQuads(s)) {
    if (up) {
      fillRect(x + q.v0 * scale, y - q.u1 * scale, x + q.v1 * scale, y - q.u0 * scale, c);
    } else {
      fillRect(x + q.u0 * scale, y + q.v0 * scale, x + q.u1 * scale, y + q.v1 * scale, c);
    }
  }
}

void Canvas::text(double x, double y, const std::string& s, double scale, Rgb c) {
  drawText(x, y, s, scale, c, false);
}

void Canvas::textUp(double x, double y, const std::string& s, double scale, Rgb c) {
  drawText(x, y, s, scale, c, true);
}

double Canvas::textWidth(const std::string& s, double scale) {
  std::vector<char> text(s.begin(), s.end());
  text.push_back('\0');
  return stb_easy_font_width(text.data()) * scale;
}

double Canvas::textHeight(const std::string& s, double scale) {
  // stb_easy_font_height counts a 12-unit line box; capitals occupy its top 7 units, so one
  // line of text is drawn 7 units tall (descenders reach 9). We report the visible height.
  std::vector<char> text(s.begin(), s.end());
  text.push_back('\0');
  return (stb_easy_font_height(text.data()) - 5) * scale;
}

void writePng(const Canvas& canvas, const std::filesystem::path& file) {
  if (!stbi_write_png(file.string().c_str(), canvas.width(), canvas.height(), 3, canvas.bytes().data(),
                      canvas.width() * 3)) {
    throw Error("cannot write '" + file.string() + "'");
  }
}

}  // namespace real::tool
