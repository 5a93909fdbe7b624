#include "real/baselines/nearest_frontier.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <utility>

#include "real/map/detail/voxel_grid.hpp"

namespace real {

void NearestFrontierOptions::validate() const {
  vehicle.validate("NearestFrontierOptions.vehicle");
  detail::requirePositive(goal_distance, "NearestFrontierOptions.goal_distance");
  detail::require(min_region_size >= 1, "NearestFrontierOptions.min_region_size must be >= 1, got " +
                                            std::to_string(min_region_size));
  detail::requireNonNegative(search_margin, "NearestFrontierOptions.search_margin");
  detail::requireNonNegative(sweep_angle, "NearestFrontierOptions.sweep_angle");
  detail::requireNonNegative(visited_radius, "NearestFrontierOptions.visited_radius");
  detail::require(max_expansions >= 1, "NearestFrontierOptions.max_expansions must be >= 1, got 0");
}

namespace {

struct Step {
  VoxelIndex d;
  double cost;
};

const std::vector<Step>& steps26(double res) {
  static thread_local std::vector<Step> steps;
  static thread_local double for_res = -1.0;
  if (for_res != res) {
    steps.clear();
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z) {
          if (x == 0 && y == 0 && z == 0) continue;
          steps.push_back(Step{VoxelIndex(x, y, z), res * std::sqrt(static_cast<double>(x * x + y * y + z * z))});
        }
    for_res = res;
  }
  return steps;
}

/// One Dijkstra over the nodes whose ball of `node_radius` is free.
FrontierSearchResult search(const MapView& map, const Vec3& start_W, const std::vector<Vec3>& frontier_W,
                            const NearestFrontierOptions& o, double node_radius) {
  FrontierSearchResult out;
  const detail::VoxelGrid grid(map);
  const double res = map.resolution();
  const double link_radius = o.vehicle.sampleClearance();
  constexpr std::uint8_t kUnchecked = 0, kClear = 1, kBlocked = 2;
  std::vector<std::uint8_t> clear(grid.size(), kUnchecked);
  const auto isNode = [&](const VoxelIndex& v) {
    if (!grid.contains(v)) return false;
    std::uint8_t& c = clear[grid.linear(v)];
    if (c == kUnchecked) c = map.isSphereFree(map.centerOf(v), node_radius) ? kClear : kBlocked;
    return c == kClear;
  };

  // Goals: every voxel within goal_distance of a target cell that sees the cell, and the cells
  // above and below it, within the camera's vertical field of view (a forward camera cannot see
  // a cell right below it, nor the unknown cell above a frontier cell under the ceiling of V).
  std::vector<std::uint8_t> goal(grid.size(), 0);
  const int reach = static_cast<int>(std::floor(o.goal_distance / res));
  const double gd2 = o.goal_distance * o.goal_distance;
  const double slope = std::tan(0.5 * o.vehicle.camera.verticalFov());
  for (const Vec3& f : frontier_W) {
    const VoxelIndex c = map.voxelOf(f);
    for (int x = -reach; x <= reach; ++x)
      for (int y = -reach; y <= reach; ++y)
        for (int z = -reach; z <= reach; ++z) {
          if (res * res * static_cast<double>(x * x + y * y + z * z) > gd2) continue;
          if (std::abs(z) + 1 > slope * std::hypot(x, y)) continue;
          const VoxelIndex v = c + VoxelIndex(x, y, z);
          if (grid.contains(v)) goal[grid.linear(v)] = 1;
        }
  }

  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  constexpr std::uint32_t kStart = kNone - 1;
  std::vector<double> g(grid.size(), std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> parent(grid.size(), kNone);
  std::vector<std::uint8_t> closed(grid.size(), 0);
  using Entry = std::pair<double, std::uint32_t>;
  std::vector<Entry> heap;
  const auto later = std::greater<Entry>();
  const auto relax = [&](std::uint32_t to, double cost, std::uint32_t from) {
    if (!closed[to] && cost < g[to]) {
      g[to] = cost;
      parent[to] = from;
      heap.emplace_back(cost, to);
      std::push_heap(heap.begin(), heap.end(), later);
    }
  };
  const VoxelIndex s = map.voxelOf(start_W);
  for (int x = -2; x <= 2; ++x)
    for (int y = -2; y <= 2; ++y)
      for (int z = -2; z <= 2; ++z) {
        const VoxelIndex v = s + VoxelIndex(x, y, z);
        if (!isNode(v)) continue;
        const Vec3 c = map.centerOf(v);
        if (!map.isCapsuleFree(start_W, c, link_radius)) continue;
        relax(static_cast<std::uint32_t>(grid.linear(v)), (c - start_W).norm(), kStart);
      }
  if (heap.empty()) {
    out.status = FrontierSearchStatus::StartBlocked;
    return out;
  }
  const std::vector<Step>& steps = steps26(res);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const std::uint32_t u = heap.back().second;
    heap.pop_back();
    if (closed[u]) continue;
    closed[u] = 1;
    if (++out.expanded > o.max_expansions) break;
    if (goal[u]) {
      std::vector<Vec3> reversed;
      for (std::uint32_t k = u; k != kStart && k != kNone; k = parent[k]) reversed.push_back(map.centerOf(grid.voxel(k)));
      reversed.push_back(start_W);
      out.path_W.assign(reversed.rbegin(), reversed.rend());
      out.status = FrontierSearchStatus::Found;
      out.goal_W = out.path_W.back();
      out.length = g[u];
      double best = std::numeric_limits<double>::infinity();
      for (const Vec3& f : frontier_W) {
        const double d = (f - out.goal_W).squaredNorm();
        if (d < best) {
          best = d;
          out.frontier_W = f;
        }
      }
      return out;
    }
    const VoxelIndex vu = grid.voxel(u);
    for (const Step& st : steps) {
      const VoxelIndex v = vu + st.d;
      if (!isNode(v)) continue;
      relax(static_cast<std::uint32_t>(grid.linear(v)), g[u] + st.cost, u);
    }
  }
  out.status = FrontierSearchStatus::Unreachable;
  return out;
}

}  // namespace

FrontierSearchResult searchNearestFrontier(const MapView& map, const Vec3& start_W,
                                           const std::vector<Vec3>& frontier_W,
                                           const NearestFrontierOptions& options) {
  detail::requireFinite(start_W, "searchNearestFrontier start_W");
  if (frontier_W.empty()) {
    FrontierSearchResult none;
    none.status = FrontierSearchStatus::NoTarget;
    return none;
  }
  const double r = options.vehicle.sampleClearance();
  FrontierSearchResult first = search(map, start_W, frontier_W, options, r + options.search_margin);
  if (first.status != FrontierSearchStatus::Found) return first;
  bool all_clear = true;
  for (std::size_t i = 1; i < first.path_W.size() && all_clear; ++i) {
    all_clear = map.isCapsuleFree(first.path_W[i - 1], first.path_W[i], r);
  }
  if (all_clear) return first;
  // A point of a step is within half the longest step (sqrt(3) res / 2) of one of its ends, so
  // with this margin every step between nodes is clear by construction.
  const double rigorous = 0.5 * std::sqrt(3.0) * map.resolution();
  return search(map, start_W, frontier_W, options, r + std::max(rigorous, options.search_margin));
}

std::vector<Vec3> shortcutPath(const MapView& map, const std::vector<Vec3>& path_W, double radius) {
  if (path_W.size() <= 2) return path_W;
  std::vector<Vec3> out{path_W.front()};
  std::size_t i = 0;
  while (i + 1 < path_W.size()) {
    std::size_t j = i + 1;
    while (j + 1 < path_W.size() && map.isCapsuleFree(path_W[i], path_W[j + 1], radius)) ++j;
    out.push_back(path_W[j]);
    i = j;
  }
  return out;
}

}  // namespace real
