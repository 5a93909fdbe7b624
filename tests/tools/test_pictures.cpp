#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include "real-explore/canvas.hpp"
#include "real-explore/pictures.hpp"
#include "real-explore/plot.hpp"
#include "real/core/error.hpp"
#include "real/map/grid_map.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;
using Catch::Matchers::Contains;
namespace tc = real::tool::topdown_colours;

namespace {

constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kWhite{255, 255, 255};

Aabb box(double x0, double y0, double z0, double x1, double y1, double z1) {
  Aabb b;
  b.min = Vec3(x0, y0, z0);
  b.max = Vec3(x1, y1, z1);
  return b;
}

int countColour(const Canvas& c, Rgb colour) {
  int n = 0;
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x) n += c.at(x, y) == colour;
  return n;
}

}  // namespace

TEST_CASE("Column projection agrees with a brute-force scan", "[tool][pictures]") {
  GridMap map(box(0, 0, 0, 3, 2.4, 1.5), 0.3);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> state(0, 9);
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const int s = state(rng);  // mostly unknown, some free, few occupied: all three column kinds
        map.set(VoxelIndex(x, y, z), s < 6 ? Occupancy::Unknown : s < 9 ? Occupancy::Free : Occupancy::Occupied);
      }
  // Band z in [0.4, 1.2]: voxel centres 0.45, 0.75, 1.05 (layers 1..3 of 0..4).
  const ColumnGrid g = projectColumns(map, 0.4, 1.2);
  CHECK(g.nx == hi.x() - lo.x() + 1);
  CHECK(g.ny == hi.y() - lo.y() + 1);
  int kinds[3] = {0, 0, 0};
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y) {
      bool any_occ = false, any_free = false;
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const double zc = map.centerOf(VoxelIndex(x, y, z)).z();
        if (zc < 0.4 || zc > 1.2) continue;
        any_occ |= map.occupancy(VoxelIndex(x, y, z)) == Occupancy::Occupied;
        any_free |= map.occupancy(VoxelIndex(x, y, z)) == Occupancy::Free;
      }
      const Occupancy ref = any_occ ? Occupancy::Occupied : any_free ? Occupancy::Free : Occupancy::Unknown;
      CHECK(static_cast<int>(g.at(x, y)) == static_cast<int>(ref));
      ++kinds[static_cast<int>(ref)];
    }
  CHECK(kinds[0] > 0);
  CHECK(kinds[1] > 0);
  CHECK(kinds[2] > 0);
  CHECK(g.at(hi.x() + 1, lo.y()) == Occupancy::Unknown);
}

TEST_CASE("A floor and a ceiling do not make the topdown occupied", "[tool][pictures]") {
  // A corridor 10 x 4 x 3 m fully known: floor and ceiling layers occupied, a wall block in
  // the middle occupied at every height, the rest free.
  GridMap map(box(0, 0, 0, 10, 4, 3), 0.3);
  map.fill(Occupancy::Free);
  map.setBox(box(0, 0, 0, 10, 4, 0.3), Occupancy::Occupied);
  map.setBox(box(0, 0, 2.7, 10, 4, 3), Occupancy::Occupied);
  map.setBox(box(4.5, 0, 0, 5.5, 2, 3), Occupancy::Occupied);
  const auto [z_lo, z_hi] = topdownBand(map.bounds());
  CHECK(z_lo == Approx(0.5));
  CHECK(z_hi == Approx(2.5));
  const ColumnGrid g = projectColumns(map, z_lo, z_hi);
  const auto column = [&](double x, double y) { return g.at(static_cast<int>(x / 0.3), static_cast<int>(y / 0.3)); };
  CHECK(column(2.0, 3.0) == Occupancy::Free);
  CHECK(column(5.0, 1.0) == Occupancy::Occupied);
  CHECK(column(5.0, 3.0) == Occupancy::Free);
  // Over the whole height every column would read occupied.
  const ColumnGrid all = projectColumns(map, 0.0, 3.0);
  CHECK(std::count(all.cells.begin(), all.cells.end(), Occupancy::Occupied) == static_cast<long>(all.cells.size()));
}

TEST_CASE("Topdown pixels show the map state at their world position", "[tool][pictures]") {
  // V = 10 x 8 x 2 m. Left half free, a wall block occupied at 2 <= x < 3, 1 <= y < 7 only in
  // 1.0..1.5 m (inside the projected band 0.5..1.5 m: a column is occupied if any voxel of the
  // band is), right half unknown.
  GridMap map(box(0, 0, 0, 10, 8, 2), 0.25);
  map.setBox(box(0, 0, 0, 5, 8, 2), Occupancy::Free);
  map.setBox(box(2, 1, 1.0, 3, 7, 1.5), Occupancy::Occupied);
  sim::RunRecord r;  // no paths: the map alone
  r.planner = "real";
  const Canvas c = drawTopdown(map, r);
  const TopdownFrame f = topdownFrame(map.bounds());
  CHECK(f.width_px == Approx(10 * f.pixels_per_m));
  CHECK(f.height_px == Approx(8 * f.pixels_per_m));

  // Pixel <-> world: corners of V land on the frame's corners, y grows upwards.
  const Eigen::Vector2d p00 = f.toPixel(Vec3(0, 0, 0)), p11 = f.toPixel(Vec3(10, 8, 0));
  CHECK(p00.x() == Approx(f.left));
  CHECK(p00.y() == Approx(f.top + f.height_px));
  CHECK(p11.x() == Approx(f.left + f.width_px));
  CHECK(p11.y() == Approx(f.top));
  const Eigen::Vector2d w = f.toWorld(static_cast<int>(f.toPixel(Vec3(4.3, 6.1, 0)).x()),
                                      static_cast<int>(f.toPixel(Vec3(4.3, 6.1, 0)).y()));
  // The pixel containing a point has its centre within half a pixel of it.
  CHECK(std::abs(w.x() - 4.3) <= 0.5 / f.pixels_per_m + 1e-9);
  CHECK(std::abs(w.y() - 6.1) <= 0.5 / f.pixels_per_m + 1e-9);

  const auto colourAt = [&](double x, double y) {
    const Eigen::Vector2d p = f.toPixel(Vec3(x, y, 0));
    return c.at(static_cast<int>(p.x()), static_cast<int>(p.y()));
  };
  CHECK(colourAt(1.0, 4.0) == tc::kFree);
  CHECK(colourAt(4.0, 0.5) == tc::kFree);
  CHECK(colourAt(2.5, 4.0) == tc::kOccupied);
  CHECK(colourAt(2.5, 1.2) == tc::kOccupied);
  CHECK(colourAt(7.5, 4.0) == tc::kUnknown);
  CHECK(colourAt(9.5, 7.5) == tc::kUnknown);
  CHECK(colourAt(3.2, 4.0) == tc::kFree);  // just right of the wall
  // Map area: each colour covers the share of V it should (frame lines excluded, so loose).
  const double area = f.width_px * f.height_px;
  CHECK(countColour(c, tc::kUnknown) / area == Approx(0.5).margin(0.02));
  CHECK(countColour(c, tc::kOccupied) / area >= 6.0 / 80.0 * 0.95);
}

TEST_CASE("Topdown draws the true path over the map", "[tool][pictures]") {
  GridMap map(box(0, 0, 0, 10, 8, 2), 0.25);
  map.fill(Occupancy::Free);
  sim::RunRecord r;
  r.trajectory_gt = {{0, Vec3(1, 4, 1), 0}, {10, Vec3(9, 4, 1), 0}};
  r.loop_closure_points = {Vec3(5, 2, 1)};
  const Canvas c = drawTopdown(map, r);
  const TopdownFrame f = topdownFrame(map.bounds());
  const Eigen::Vector2d mid = f.toPixel(Vec3(5, 4, 1));
  CHECK(c.at(static_cast<int>(mid.x()), static_cast<int>(mid.y())) == tc::kTruePath);
  const Eigen::Vector2d lc = f.toPixel(Vec3(5, 2, 1));
  // The ring's radius is 9 px: its rim passes 9 px right of the centre, the centre stays free.
  CHECK(c.at(static_cast<int>(lc.x() + 9), static_cast<int>(lc.y())) == tc::kLoopClosure);
  CHECK(c.at(static_cast<int>(lc.x()), static_cast<int>(lc.y())) == tc::kFree);
  const Eigen::Vector2d start = f.toPixel(Vec3(1, 4, 1)), end = f.toPixel(Vec3(9, 4, 1));
  CHECK(c.at(static_cast<int>(start.x()), static_cast<int>(start.y())) == tc::kStart);
  CHECK(c.at(static_cast<int>(end.x()), static_cast<int>(end.y())) == tc::kEnd);
}

TEST_CASE("Canvas lines, discs and text cover the pixels they should", "[tool][pictures]") {
  Canvas c(200, 100, kWhite);
  c.line({20.0, 50.0}, {180.0, 50.0}, 5.0, kBlack);
  // Column 100: pixel centres within 2.5 px of y = 50 are y = 48..51 (centres 48.5..51.5) fully,
  // and 47 / 52 (centres 2.5 px away) half; nothing beyond.
  for (int y = 48; y <= 51; ++y) CHECK(c.at(100, y) == kBlack);
  CHECK(c.at(100, 45) == kWhite);
  CHECK(c.at(100, 54) == kWhite);
  CHECK(c.at(10, 50) == kWhite);  // before the round cap (cap radius 2.5 px)

  Canvas d(100, 100, kWhite);
  d.disc({50.0, 50.0}, 20.0, kBlack);
  // Anti-aliased edge: fully covered pixels are those with centres within r - 0.5 = 19.5 px;
  // a lattice count of a disc of radius R is pi R^2 to within about R, so bracket it by the
  // discs of radius 19 and 20.
  const int n = countColour(d, kBlack);
  CHECK(n > M_PI * 19.0 * 19.0);
  CHECK(n < M_PI * 20.0 * 20.0);

  Canvas t(300, 60, kWhite);
  const std::string s = "real 1.5 m/s";
  t.text(10, 10, s, 2.0, kBlack);
  int inside = 0, outside = 0;
  const double w = Canvas::textWidth(s, 2.0), h = Canvas::textHeight(s, 2.0);
  for (int y = 0; y < t.height(); ++y)
    for (int x = 0; x < t.width(); ++x) {
      if (t.at(x, y) != kBlack) continue;
      const bool in_box = x >= 10 && x < 10 + w && y >= 10 && y < 10 + h + 4;  // +4: descenders
      (in_box ? inside : outside) += 1;
    }
  CHECK(inside > 50);
  CHECK(outside == 0);
  REQUIRE_THROWS_WITH(Canvas(0, 10, kWhite), Contains("0 x 10"));
  REQUIRE_THROWS_WITH(c.at(200, 0), Contains("outside"));
}

TEST_CASE("PNG files hold the canvas exactly", "[tool][pictures]") {
  Canvas c(64, 32, Rgb{10, 20, 30});
  c.disc({20, 16}, 8, Rgb{200, 10, 10});
  c.text(30, 5, "ok", 2, kBlack);
  const auto dir = test::freshDir("pictures_png");
  writePng(c, dir / "c.png");
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load((dir / "c.png").c_str(), &w, &h, &n, 3);
  REQUIRE(data != nullptr);
  CHECK(w == 64);
  CHECK(h == 32);
  CHECK(std::equal(c.bytes().begin(), c.bytes().end(), data));
  stbi_image_free(data);
  REQUIRE_THROWS_WITH(writePng(c, "/nonexistent/dir/c.png"), Contains("/nonexistent/dir/c.png"));
}

TEST_CASE("APE plot gives each planner its own colour", "[tool][pictures]") {
  ApePanel panel;
  panel.title = "v_max = 1.5 m/s";
  for (std::size_t k = 0; k < 3; ++k) {
    ApeSeries s;
    s.label = "planner " + std::to_string(k);
    s.colour = k;
    for (int i = 0; i <= 100; ++i) s.samples.push_back({1.0 * i, 0.0, 0.01 * i * (k + 1)});
    panel.series.push_back(s);
  }
  const Canvas c = drawApe({panel, panel});
  for (std::size_t k = 0; k < 3; ++k) CHECK(countColour(c, palette::series()[k]) > 200);
  CHECK(countColour(c, palette::series()[3]) == 0);
}
