#pragma once

#include <string>
#include <vector>

#include "real-explore/canvas.hpp"
#include "real/map/map_view.hpp"
#include "real/sim/run_record.hpp"

namespace real::tool {

/// The map seen from above: per (x, y) column of voxels whose centres lie in a height band,
/// Occupied if any of them is occupied, else Free if any is free, else Unknown.
struct ColumnGrid {
  int ix0 = 0, iy0 = 0;  ///< voxel index of column (0, 0)
  int nx = 0, ny = 0;    ///< columns per axis
  std::vector<Occupancy> cells;  ///< row-major, x fastest

  /// State of the column of voxel indices (ix, iy); Unknown outside the grid.
  Occupancy at(int ix, int iy) const;
};
/// Projects the voxels of `map` with centre height in [z_lo, z_hi] [m].
ColumnGrid projectColumns(const MapView& map, double z_lo, double z_hi);

/// The height band topdown.png projects: V without its bottom and top `min(0.5 m, height / 4)`,
/// so that a floor or ceiling (seen in every column) does not turn the whole picture occupied.
std::pair<double, double> topdownBand(const Aabb& bounds);

/// Where the map lands in topdown.png: world x grows right, world y grows up, `pixels_per_m`
/// pixels per metre, V's corner (min.x, max.y) at pixel position (left, top).
struct TopdownFrame {
  double left = 0, top = 0;     ///< [px]
  double pixels_per_m = 1.0;    ///< [px/m]
  double x_min = 0, y_max = 0;  ///< [m]
  double width_px = 0, height_px = 0;  ///< [px] size of V's rectangle

  Eigen::Vector2d toPixel(const Vec3& p_W) const {
    return {left + (p_W.x() - x_min) * pixels_per_m, top + (y_max - p_W.y()) * pixels_per_m};
  }
  /// World (x, y) [m] of the centre of pixel (i, j).
  Eigen::Vector2d toWorld(int i, int j) const {
    return {x_min + (i + 0.5 - left) / pixels_per_m, y_max - (j + 0.5 - top) / pixels_per_m};
  }
};
/// The frame drawTopdown() uses for a map with these bounds.
TopdownFrame topdownFrame(const Aabb& bounds);

/// Colours of the map in topdown.png (and its legend).
namespace topdown_colours {
inline constexpr Rgb kFree{255, 255, 255};
inline constexpr Rgb kOccupied{40, 40, 48};
inline constexpr Rgb kUnknown{188, 195, 207};
inline constexpr Rgb kTruePath{0, 114, 178};
inline constexpr Rgb kEstimatedPath{230, 110, 0};
inline constexpr Rgb kGraph{0, 158, 115};
inline constexpr Rgb kGlobalPath{170, 120, 220};
inline constexpr Rgb kLoopClosure{214, 0, 128};
inline constexpr Rgb kStart{0, 190, 60};
inline constexpr Rgb kEnd{225, 20, 20};
}  // namespace topdown_colours

/// topdown.png: the planner's map from above, true and estimated paths, pose-graph nodes and
/// edges, global paths, loop closures, start and end, legend, scale bar and a title line with
/// planner, world, v_max, coverage and time.
Canvas drawTopdown(const MapView& map, const sim::RunRecord& record);

/// coverage.png: coverage [%] and pose error [m] against simulated time, with t90/t95/t99 and
/// loop closures marked.
Canvas drawCoverage(const sim::RunRecord& record);

/// One curve of ape.png.
struct ApeSeries {
  std::string label;  ///< e.g. "real (seed 3, 160 s)"
  std::vector<sim::TimelineSample> samples;
  std::size_t colour = 0;  ///< index into palette::series(), the same planner keeps its colour
};
/// One panel of ape.png (one speed).
struct ApePanel {
  std::string title;
  std::vector<ApeSeries> series;
};
/// ape.png (the paper's Fig. 6): pose error against time, one colour per series, a circle at
/// each series' end; panels stacked top to bottom.
Canvas drawApe(const std::vector<ApePanel>& panels);

}  // namespace real::tool
