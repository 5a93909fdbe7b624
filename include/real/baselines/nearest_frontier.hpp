#pragma once

#include <cstddef>
#include <vector>

#include "real/baselines/baseline_vehicle.hpp"
#include "real/core/types.hpp"
#include "real/map/map_view.hpp"

namespace real {

/// Options of the nearest-frontier baseline (Yamauchi 1997; docs/baselines.md): repeatedly fly
/// the shortest path to the nearest accessible, unvisited frontier region.
struct NearestFrontierOptions {
  BaselineVehicle vehicle;       ///< the same vehicle, sensor and map as REAL
  /// [m] a voxel whose centre lies within this of a target frontier cell, and sees it (and the
  /// cells above and below it) within the camera's vertical field of view, is a goal: the vehicle cannot stand on a frontier cell
  /// (it borders unknown space, and unknown is never free), so it flies to the nearest clear
  /// place next to it from which its forward camera, turned to the cell, sees it.
  double goal_distance = 1.5;
  /// [cells] frontier regions (clusters) smaller than this are ignored (Yamauchi's minimum
  /// region size, against sensor noise).
  int min_region_size = 4;
  /// [m] the search's nodes keep vehicle_radius + this free. Half a voxel makes a path through
  /// nodes nearly always clear; every path is then checked edge by edge with the vehicle's own
  /// clearance, and searched again with the rigorous margin (half the longest step plus the
  /// sampling margin) when an edge fails.
  double search_margin = 0.15;
  /// Yamauchi's 360 degree sensor sweep when a goal is reached (a forward camera turns in place).
  bool sweep_on_arrival = true;
  /// [m] after the sweep, frontier cells within this of the vehicle join the visited list
  /// (Yamauchi adds the location to the visited frontiers): what a full turn there did not
  /// resolve cannot be seen from there (the floor under a forward camera, for instance).
  double visited_radius = 2.0;
  double sweep_angle = 6.283185307179586;  ///< [rad] how far the sweep turns
  /// Re-target in flight when every frontier cell of the current target has been seen (is no
  /// longer frontier). Yamauchi's robot drove on to its destination; re-targeting only saves
  /// the baseline time (docs/baselines.md).
  bool retarget_in_flight = true;
  std::size_t max_expansions = 20000000;  ///< [nodes] search budget (a V of 60 M voxels fits)

  /// Throws real::Error naming the first invalid field ("NearestFrontierOptions.goal_distance
  /// must be > 0, got -1").
  void validate() const;
};

/// Expected outcomes of the nearest-frontier search.
enum class FrontierSearchStatus {
  Found,         ///< path_W leads to the nearest goal
  NoTarget,      ///< no target frontier cell given
  StartBlocked,  ///< no search node is reachable in a straight, clear line from the start
  Unreachable,   ///< no goal is connected to the start (or the budget ran out)
};

/// The value's name, e.g. "found" (static storage).
inline const char* toString(FrontierSearchStatus value) {
  switch (value) {
    case FrontierSearchStatus::Found: return "found";
    case FrontierSearchStatus::NoTarget: return "no-target";
    case FrontierSearchStatus::StartBlocked: return "start-blocked";
    case FrontierSearchStatus::Unreachable: return "unreachable";
  }
  return "unknown";
}

/// What searchNearestFrontier found.
struct FrontierSearchResult {
  FrontierSearchStatus status = FrontierSearchStatus::Unreachable;
  /// [m] the start, then voxel centres to the goal; consecutive points are joined by straight
  /// segments whose capsule of the vehicle's sample clearance is free.
  std::vector<Vec3> path_W;
  Vec3 goal_W = Vec3::Zero();      ///< [m] the goal voxel's centre
  Vec3 frontier_W = Vec3::Zero();  ///< [m] the target frontier cell nearest to the goal
  double length = 0.0;             ///< [m] search cost of the path (its length)
  std::size_t expanded = 0;        ///< nodes settled
};

/// The nearest goal by path length: Dijkstra (A* with a zero heuristic, since the goal set is
/// every voxel within goal_distance of any target cell and which one is nearest is what is asked)
/// over the 26-connected grid of voxel centres whose ball of radius r + margin is free, r the
/// vehicle's sample clearance. The start position joins the grid through straight, clear links
/// to the nodes within two voxels. `frontier_W` are the target frontier cell centres.
FrontierSearchResult searchNearestFrontier(const MapView& map, const Vec3& start_W,
                                           const std::vector<Vec3>& frontier_W,
                                           const NearestFrontierOptions& options);

/// The same path with waypoints dropped while the straight segment that skips them stays clear
/// (capsule of radius `radius`); the first and last points are kept.
std::vector<Vec3> shortcutPath(const MapView& map, const std::vector<Vec3>& path_W, double radius);

}  // namespace real
