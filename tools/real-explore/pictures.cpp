#include "real-explore/pictures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "real-explore/plot.hpp"

namespace real::tool {
namespace {

using Vec2 = Eigen::Vector2d;
namespace tc = topdown_colours;

constexpr double kMapMaxWidth = 1000.0;   // [px]
constexpr double kMapMaxHeight = 820.0;   // [px]
constexpr double kMargin = 70.0;          // [px] left of the map (tick labels)
constexpr double kTitleBand = 70.0;       // [px] above the map
constexpr double kBottomBand = 110.0;     // [px] below the map (ticks, scale bar, note)
constexpr double kLegendWidth = 270.0;    // [px] right of the map

std::string fmt(const char* format, double v) {
  if (std::abs(v) < 1e-9) v = 0.0;  // no "-0"
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string timeSummary(const sim::RunRecord& r) {
  if (r.exploration_time_s) return std::string(sim::toString(r.outcome)) + " in " + fmt("%.1f s", *r.exploration_time_s);
  return std::string(sim::toString(r.outcome)) + " at " + fmt("%.1f s", r.sim_time_s);
}

std::string runTitle(const sim::RunRecord& r) {
  return r.planner + " | " + r.world + " | v_max " + fmt("%g m/s", r.v_max) + " | seed " +
         std::to_string(r.seed);
}

std::vector<Vec2> toPixels(const TopdownFrame& f, const std::vector<sim::TimedPose>& poses) {
  std::vector<Vec2> px;
  px.reserve(poses.size());
  for (const auto& p : poses) px.push_back(f.toPixel(p.p_W));
  return px;
}

void marker(Canvas& c, const Vec2& p, Rgb fill) {
  c.disc(p, 8.0, palette::kText);
  c.disc(p, 6.0, fill);
}

}  // namespace

Occupancy ColumnGrid::at(int ix, int iy) const {
  const int i = ix - ix0, j = iy - iy0;
  if (i < 0 || j < 0 || i >= nx || j >= ny) return Occupancy::Unknown;
  return cells[static_cast<std::size_t>(j) * nx + i];
}

std::pair<double, double> topdownBand(const Aabb& bounds) {
  const double margin = std::min(0.5, 0.25 * bounds.size().z());
  return {bounds.min.z() + margin, bounds.max.z() - margin};
}

ColumnGrid projectColumns(const MapView& map, double z_lo, double z_hi) {
  VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  const double res = map.resolution();
  lo.z() = std::max(lo.z(), static_cast<int>(std::ceil(z_lo / res - 0.5)));   // centre >= z_lo
  hi.z() = std::min(hi.z(), static_cast<int>(std::floor(z_hi / res - 0.5)));  // centre <= z_hi
  ColumnGrid g;
  g.ix0 = lo.x();
  g.iy0 = lo.y();
  g.nx = std::max(0, hi.x() - lo.x() + 1);
  g.ny = std::max(0, hi.y() - lo.y() + 1);
  g.cells.assign(static_cast<std::size_t>(g.nx) * g.ny, Occupancy::Unknown);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      Occupancy column = Occupancy::Unknown;
      for (int z = lo.z(); z <= hi.z() && column != Occupancy::Occupied; ++z) {
        const Occupancy o = map.occupancy(VoxelIndex(g.ix0 + i, g.iy0 + j, z));
        if (o == Occupancy::Occupied || (o == Occupancy::Free && column == Occupancy::Unknown)) column = o;
      }
      g.cells[static_cast<std::size_t>(j) * g.nx + i] = column;
    }
  }
  return g;
}

TopdownFrame topdownFrame(const Aabb& bounds) {
  const Vec3 size = bounds.size();
  TopdownFrame f;
  f.pixels_per_m = std::min(kMapMaxWidth / size.x(), kMapMaxHeight / size.y());
  f.left = kMargin;
  f.top = kTitleBand;
  f.x_min = bounds.min.x();
  f.y_max = bounds.max.y();
  f.width_px = std::round(size.x() * f.pixels_per_m);
  f.height_px = std::round(size.y() * f.pixels_per_m);
  return f;
}

Canvas drawTopdown(const MapView& map, const sim::RunRecord& r) {
  const TopdownFrame f = topdownFrame(map.bounds());
  const int width = static_cast<int>(f.left + f.width_px + 30 + kLegendWidth + 20);
  const int height = static_cast<int>(std::max(f.top + f.height_px + kBottomBand, f.top + 275.0));  // legend: 252 px
  Canvas c(width, height, palette::kWhite);

  // The map, one pixel at a time from its column.
  const auto [z_lo, z_hi] = topdownBand(map.bounds());
  const ColumnGrid g = projectColumns(map, z_lo, z_hi);
  const double res = map.resolution();
  for (int j = static_cast<int>(f.top); j < static_cast<int>(f.top + f.height_px); ++j) {
    for (int i = static_cast<int>(f.left); i < static_cast<int>(f.left + f.width_px); ++i) {
      const Vec2 w = f.toWorld(i, j);
      const Occupancy o = g.at(static_cast<int>(std::floor(w.x() / res)), static_cast<int>(std::floor(w.y() / res)));
      c.set(i, j, o == Occupancy::Occupied ? tc::kOccupied : o == Occupancy::Free ? tc::kFree : tc::kUnknown);
    }
  }
  c.rect(f.left - 2, f.top - 2, f.left + f.width_px + 2, f.top + f.height_px + 2, 2.0, palette::kFrame);

  // Metre ticks along the bottom and left edges, at least ~60 px apart.
  const Aabb& b = map.bounds();
  const auto tickTarget = [](double pixels) { return std::clamp(static_cast<int>(pixels / 60.0), 2, 8); };
  const int nx = tickTarget(f.width_px), ny = tickTarget(f.height_px);
  const char* x_format = niceStep(b.size().x(), nx) < 1.0 ? "%.1f" : "%.0f";
  const char* y_format = niceStep(b.size().y(), ny) < 1.0 ? "%.1f" : "%.0f";
  for (double x : ticks(b.min.x(), b.max.x(), nx)) {
    const Vec2 p = f.toPixel(Vec3(x, b.min.y(), 0));
    c.line({p.x(), p.y() + 2}, {p.x(), p.y() + 8}, 1.5, palette::kFrame);
    const std::string s = fmt(x_format, x);
    c.text(p.x() - 0.5 * Canvas::textWidth(s, 2), p.y() + 12, s, 2, palette::kText);
  }
  for (double y : ticks(b.min.y(), b.max.y(), ny)) {
    const Vec2 p = f.toPixel(Vec3(b.min.x(), y, 0));
    c.line({p.x() - 8, p.y()}, {p.x() - 2, p.y()}, 1.5, palette::kFrame);
    const std::string s = fmt(y_format, y);
    c.text(p.x() - 12 - Canvas::textWidth(s, 2), p.y() - 7, s, 2, palette::kText);
  }

  // Pose graph, global paths, paths, loop closures, start and end.
  for (const auto& [i, j] : r.graph_edges) {
    if (i < 0 || j < 0 || i >= static_cast<int>(r.graph_nodes.size()) || j >= static_cast<int>(r.graph_nodes.size())) continue;
    c.line(f.toPixel(r.graph_nodes[i]), f.toPixel(r.graph_nodes[j]), 1.2, tc::kGraph);
  }
  for (const Vec3& n : r.graph_nodes) c.disc(f.toPixel(n), 2.5, tc::kGraph);
  for (const auto& path : r.global_paths) {
    std::vector<Vec2> px;
    for (const Vec3& p : path) px.push_back(f.toPixel(p));
    c.polyline(px, 7.0, tc::kGlobalPath);
  }
  c.polyline(toPixels(f, r.trajectory_est), 2.0, tc::kEstimatedPath);
  c.polyline(toPixels(f, r.trajectory_gt), 2.5, tc::kTruePath);
  for (const Vec3& p : r.loop_closure_points) c.ring(f.toPixel(p), 9.0, 3.0, tc::kLoopClosure);
  if (!r.trajectory_gt.empty()) {
    marker(c, f.toPixel(r.trajectory_gt.front().p_W), tc::kStart);
    marker(c, f.toPixel(r.trajectory_gt.back().p_W), tc::kEnd);
  }

  // Title, legend, scale bar.
  c.text(f.left, 14, runTitle(r), 3, palette::kText);
  const std::string known = r.timeline.empty() ? "" : fmt(" (known %.1f %%)", 100.0 * r.timeline.back().known);
  c.text(f.left, 44, "coverage " + fmt("%.1f %%", 100.0 * r.coverage) + known + " | " + timeSummary(r) +
                         " | path " + fmt("%.0f m", r.path_length_m) + " | " +
                         std::to_string(r.loop_closures) + " loop closures",
         2, palette::kText);
  using M = LegendEntry::Mark;
  drawLegend(c, f.left + f.width_px + 30, f.top,
             {{"free", tc::kFree, M::Square},
              {"occupied", tc::kOccupied, M::Square},
              {"unknown", tc::kUnknown, M::Square},
              {"true path", tc::kTruePath, M::Line},
              {"estimated path", tc::kEstimatedPath, M::Line},
              {"global path", tc::kGlobalPath, M::Line},
              {"pose graph", tc::kGraph, M::Disc},
              {"loop closure", tc::kLoopClosure, M::Ring},
              {"start", tc::kStart, M::Disc},
              {"end", tc::kEnd, M::Disc}});
  const double bar_m = niceStep(b.size().x(), 5);
  const double x0 = f.left, y0 = f.top + f.height_px + 50, x1 = x0 + bar_m * f.pixels_per_m;
  c.fillRect(x0, y0, x1, y0 + 6, palette::kText);
  c.fillRect(x0, y0 - 6, x0 + 2, y0 + 12, palette::kText);
  c.fillRect(x1 - 2, y0 - 6, x1, y0 + 12, palette::kText);
  c.text(x1 + 12, y0 - 4, fmt("%g m", bar_m), 2, palette::kText);
  c.text(x0, y0 + 26,
         "axes in metres (x right, y up); the map seen from above between z = " + fmt("%.3g", z_lo) +
             fmt(" and %.3g m", z_hi),
         2, palette::kText);
  return c;
}

Canvas drawCoverage(const sim::RunRecord& r) {
  Canvas c(1100, 800, palette::kWhite);
  double t_end = r.sim_time_s, ape_max = 0.0;
  for (const auto& s : r.timeline) {
    t_end = std::max(t_end, s.t);
    ape_max = std::max(ape_max, s.ape_m);
  }
  const double x1 = niceCeil(t_end, 8);
  Axes cov{110, 110, 1060, 370, 0, x1, 0, 100};
  Axes ape{110, 480, 1060, 710, 0, x1, 0, niceCeil(std::max(ape_max, 0.1), 5)};
  c.text(110, 14, "coverage and pose error against time", 3, palette::kText);
  c.text(110, 46, runTitle(r) + " | " + timeSummary(r), 2, palette::kText);
  drawAxes(c, cov, "simulated time [s]", "coverage [%]");
  drawAxes(c, ape, "simulated time [s]", "pose error [m]");

  std::vector<Vec2> cov_px, known_px, ape_px;
  for (const auto& s : r.timeline) {
    cov_px.push_back(cov.toPixel(s.t, 100.0 * s.coverage));
    known_px.push_back(cov.toPixel(s.t, 100.0 * s.known));
    ape_px.push_back(ape.toPixel(s.t, s.ape_m));
  }
  const Rgb blue = palette::series()[0], orange = palette::series()[1], grey{110, 110, 110};
  const Rgb light_blue{150, 190, 230};
  int k = 0;
  for (const auto& [level, t] : {std::pair{90.0, r.t90_s}, std::pair{95.0, r.t95_s}, std::pair{99.0, r.t99_s}}) {
    ++k;
    if (!t) continue;
    const Vec2 p = cov.toPixel(*t, level);
    c.dashedLine({p.x(), p.y()}, {p.x(), cov.bottom}, 1.5, grey);
    const std::string s = fmt("t%.0f = ", level) + fmt("%.0f s", *t);
    c.text(p.x() - 6 - Canvas::textWidth(s, 2), cov.bottom - 20.0 * k, s, 2, grey);
  }
  for (const auto& e : r.events) {
    if (e.kind != "loop_closure") continue;
    const double px = ape.toPixel(e.t, 0).x();
    c.dashedLine({px, ape.top}, {px, ape.bottom}, 1.5, topdown_colours::kLoopClosure, 4, 4);
  }
  c.polyline(known_px, 1.5, light_blue);
  c.polyline(cov_px, 2.5, blue);
  c.polyline(ape_px, 2.5, orange);
  if (r.exploration_time_s) {
    c.ring(cov.toPixel(*r.exploration_time_s, 100.0 * r.coverage), 7.0, 2.5, palette::kText);
  }
  using M = LegendEntry::Mark;
  drawLegendRow(c, cov.right, cov.top - 16,
                {{"coverage (labelled right)", blue, M::Line}, {"known (any label)", light_blue, M::Line},
                 {"t90 / t95 / t99", grey, M::Dashed},
                 {"end of exploration", palette::kText, M::Ring}});
  drawLegendRow(c, ape.right, ape.top - 16,
                {{"|p_est - p_true| [m]", orange, M::Line}, {"loop closure", topdown_colours::kLoopClosure, M::Dashed}});
  return c;
}

Canvas drawApe(const std::vector<ApePanel>& panels) {
  const int panel_h = 340;
  double legend_w = 0.0;
  for (const auto& panel : panels) {
    std::vector<LegendEntry> entries;
    for (const auto& s : panel.series) entries.push_back({s.label, palette::kText, LegendEntry::Mark::Line});
    legend_w = std::max(legend_w, legendWidth(entries));
  }
  Canvas c(static_cast<int>(1060 + 30 + legend_w + 20), 60 + panel_h * static_cast<int>(std::max<std::size_t>(panels.size(), 1)),
           palette::kWhite);
  c.text(110, 16, "absolute pose error of the median run (by exploration time); circle: end of the run", 2.5,
         palette::kText);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const ApePanel& panel = panels[k];
    double t_end = 1.0, ape_max = 0.1;
    for (const auto& s : panel.series) {
      for (const auto& p : s.samples) {
        t_end = std::max(t_end, p.t);
        ape_max = std::max(ape_max, p.ape_m);
      }
    }
    const double top = 60 + panel_h * static_cast<double>(k) + 40;
    Axes a{110, top, 1060, top + panel_h - 120, 0, niceCeil(t_end, 8), 0, niceCeil(ape_max, 5)};
    c.text(a.left, top - 30, panel.title, 2, palette::kText);
    drawAxes(c, a, "simulated time [s]", "APE [m]");
    std::vector<LegendEntry> legend;
    for (const auto& s : panel.series) {
      const Rgb colour = palette::series()[s.colour % palette::series().size()];
      std::vector<Vec2> px;
      for (const auto& p : s.samples) px.push_back(a.toPixel(p.t, p.ape_m));
      c.polyline(px, 2.5, colour);
      if (!px.empty()) c.ring(px.back(), 6.0, 2.5, colour);
      legend.push_back({s.label, colour, LegendEntry::Mark::Line});
    }
    if (!legend.empty()) drawLegend(c, a.right + 30, a.top, legend);
  }
  return c;
}

}  // namespace real::tool
