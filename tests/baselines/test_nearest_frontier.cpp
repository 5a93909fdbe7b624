#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <real/baselines/nearest_frontier.hpp>
#include <real/map/grid_map.hpp>

using real::Aabb;
using real::FrontierSearchStatus;
using real::GridMap;
using real::NearestFrontierOptions;
using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;

namespace {

NearestFrontierOptions optionsFor(const Aabb& bounds) {
  NearestFrontierOptions o;
  o.vehicle.bounds = bounds;
  return o;
}

/// A 9 x 6 x 2.4 m room, known free, with a wall across x = 4.5 that leaves a 1.8 m gap at
/// y in [4.2, 6), and random pillars: the nearest goal is found through the gap.
GridMap room(std::uint32_t seed) {
  const Aabb V{Vec3(0, 0, 0), Vec3(9, 6, 2.4)};
  GridMap map(V, 0.3);
  map.fill(Occupancy::Free);
  map.setBox(Aabb{Vec3(4.4, 0, 0), Vec3(4.7, 4.1, 2.4)}, Occupancy::Occupied);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0.5, 8.5), y(0.5, 5.5);
  for (int k = 0; k < 6; ++k) {
    const Vec3 c(x(rng), y(rng), 0.0);
    if ((c - Vec3(1.5, 1.5, 0)).norm() < 1.5 || std::abs(c.x() - 4.5) < 1.5) continue;
    map.setBox(Aabb{c + Vec3(-0.3, -0.3, 0), c + Vec3(0.3, 0.3, 2.4)}, Occupancy::Occupied);
  }
  return map;
}

/// Reference: Bellman-Ford relaxation to a fixed point over the same nodes and 26-neighbour
/// steps (a different algorithm from the search's Dijkstra), from the same start links.
double referenceDistance(const GridMap& map, const Vec3& start, const std::vector<Vec3>& targets,
                         const NearestFrontierOptions& o, double node_radius) {
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  const VoxelIndex dims = (hi - lo).array() + 1;
  const auto idx = [&](const VoxelIndex& v) {
    const VoxelIndex l = v - lo;
    return static_cast<std::size_t>((l.z() * dims.y() + l.y()) * dims.x() + l.x());
  };
  const auto inside = [&](const VoxelIndex& v) { return ((v - lo).array() >= 0).all() && ((v - hi).array() <= 0).all(); };
  const std::size_t n = static_cast<std::size_t>(dims.prod());
  std::vector<char> node(n, 0);
  std::vector<double> d(n, std::numeric_limits<double>::infinity());
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex v(x, y, z);
        node[idx(v)] = map.isSphereFree(map.centerOf(v), node_radius);
      }
  const VoxelIndex s = map.voxelOf(start);
  for (int x = -2; x <= 2; ++x)
    for (int y = -2; y <= 2; ++y)
      for (int z = -2; z <= 2; ++z) {
        const VoxelIndex v = s + VoxelIndex(x, y, z);
        if (!inside(v) || !node[idx(v)]) continue;
        if (map.isCapsuleFree(start, map.centerOf(v), o.vehicle.sampleClearance())) {
          d[idx(v)] = (map.centerOf(v) - start).norm();
        }
      }
  for (bool changed = true; changed;) {
    changed = false;
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const VoxelIndex v(x, y, z);
          if (!node[idx(v)]) continue;
          for (int a = -1; a <= 1; ++a)
            for (int b = -1; b <= 1; ++b)
              for (int c = -1; c <= 1; ++c) {
                const VoxelIndex u = v + VoxelIndex(a, b, c);
                if (u == v || !inside(u) || !node[idx(u)]) continue;
                const double via = d[idx(u)] + 0.3 * std::sqrt(static_cast<double>(a * a + b * b + c * c));
                if (via < d[idx(v)] - 1e-12) {
                  d[idx(v)] = via;
                  changed = true;
                }
              }
        }
  }
  double best = std::numeric_limits<double>::infinity();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex v(x, y, z);
        bool goal = false;
        const double slope = std::tan(0.5 * o.vehicle.camera.verticalFov());
        for (const Vec3& t : targets) {
          const Vec3 d = t - map.centerOf(v);
          goal = goal || (d.norm() <= o.goal_distance + 1e-9 && std::abs(d.z()) + 0.3 <= slope * std::hypot(d.x(), d.y()) + 1e-9);
        }
        if (goal && node[idx(v)]) best = std::min(best, d[idx(v)]);
      }
  return best;
}

}  // namespace

TEST_CASE("The nearest frontier goal is the closest by path length, as Bellman-Ford finds it", "[baselines]") {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    GridMap map = room(seed);
    const NearestFrontierOptions o = optionsFor(map.bounds());
    const Vec3 start(1.5, 1.5, 1.2);
    // Targets: two cells beyond the wall (one far along x) and one on the start's side but far.
    const std::vector<Vec3> targets{Vec3(6.15, 1.35, 1.35), Vec3(8.25, 5.25, 1.35), Vec3(0.75, 5.25, 1.35)};
    const auto r = real::searchNearestFrontier(map, start, targets, o);
    REQUIRE(r.status == FrontierSearchStatus::Found);
    const double node_radius = o.vehicle.sampleClearance() + o.search_margin;
    // The same graph and costs: equal up to summation order (1e-9 m).
    CHECK(r.length == Approx(referenceDistance(map, start, targets, o, node_radius)).margin(1e-9));
    // The goal is next to a target, and every step of the path is clear for the vehicle.
    double nearest = 1e9;
    for (const Vec3& t : targets) nearest = std::min(nearest, (t - r.goal_W).norm());
    CHECK(nearest <= o.goal_distance);
    CHECK((r.frontier_W - r.goal_W).norm() == Approx(nearest));
    for (std::size_t i = 1; i < r.path_W.size(); ++i) {
      CHECK(map.isCapsuleFree(r.path_W[i - 1], r.path_W[i], o.vehicle.sampleClearance()));
    }
    double length = 0.0;
    for (std::size_t i = 1; i < r.path_W.size(); ++i) length += (r.path_W[i] - r.path_W[i - 1]).norm();
    CHECK(length == Approx(r.length).margin(1e-9));
    // Shortcutting keeps the ends and clear segments, and never lengthens the path.
    const auto short_path = real::shortcutPath(map, r.path_W, o.vehicle.sampleClearance());
    CHECK(short_path.front() == r.path_W.front());
    CHECK(short_path.back() == r.path_W.back());
    double short_length = 0.0;
    for (std::size_t i = 1; i < short_path.size(); ++i) {
      CHECK(map.isCapsuleFree(short_path[i - 1], short_path[i], o.vehicle.sampleClearance()));
      short_length += (short_path[i] - short_path[i - 1]).norm();
    }
    CHECK(short_length <= length + 1e-9);
  }
}

TEST_CASE("The frontier search reports no target, a blocked start and an unreachable goal", "[baselines]") {
  GridMap map = room(1);
  const NearestFrontierOptions o = optionsFor(map.bounds());
  CHECK(real::searchNearestFrontier(map, Vec3(1.5, 1.5, 1.2), {}, o).status == FrontierSearchStatus::NoTarget);
  // Beside the wall: the ball of the vehicle touches it.
  CHECK(real::searchNearestFrontier(map, Vec3(4.2, 1.5, 1.2), {Vec3(8, 5, 1.2)}, o).status ==
        FrontierSearchStatus::StartBlocked);
  // Close the gap: the far side is cut off.
  map.setBox(Aabb{Vec3(4.4, 0, 0), Vec3(4.7, 6, 2.4)}, Occupancy::Occupied);
  CHECK(real::searchNearestFrontier(map, Vec3(1.5, 1.5, 1.2), {Vec3(8.25, 5.25, 1.35)}, o).status ==
        FrontierSearchStatus::Unreachable);
  // Unknown is never free: a room of unknown has no node at all.
  GridMap unknown(map.bounds(), 0.3);
  CHECK(real::searchNearestFrontier(unknown, Vec3(1.5, 1.5, 1.2), {Vec3(8, 5, 1.2)}, o).status ==
        FrontierSearchStatus::StartBlocked);
}

TEST_CASE("NearestFrontierOptions rejects bad values by name", "[baselines]") {
  NearestFrontierOptions o = optionsFor(Aabb{Vec3(0, 0, 0), Vec3(9, 6, 2.4)});
  REQUIRE_NOTHROW(o.validate());
  NearestFrontierOptions bad = o;
  bad.goal_distance = -1.0;
  REQUIRE_THROWS_WITH(bad.validate(), "NearestFrontierOptions.goal_distance must be > 0, got -1");
  bad = o;
  bad.min_region_size = 0;
  REQUIRE_THROWS_WITH(bad.validate(), "NearestFrontierOptions.min_region_size must be >= 1, got 0");
  bad = o;
  bad.search_margin = std::nan("");
  REQUIRE_THROWS_WITH(bad.validate(), Catch::StartsWith("NearestFrontierOptions.search_margin"));
  bad = o;
  bad.vehicle.v_max = 0.0;
  REQUIRE_THROWS_WITH(bad.validate(), "NearestFrontierOptions.vehicle.v_max must be > 0, got 0");
  bad = o;
  bad.vehicle.bounds = Aabb{};
  REQUIRE_THROWS_WITH(bad.validate(), Catch::StartsWith("NearestFrontierOptions.vehicle.bounds.max must exceed"));
  bad = o;
  bad.vehicle.sample_spacing = 0.5;
  REQUIRE_THROWS_WITH(bad.validate(), "NearestFrontierOptions.vehicle.sample_spacing must be <= vehicle_radius, got 0.5");
  bad.vehicle.vehicle_radius = 0.6;  // within the radius but above the refinement's 0.3 m cap
  bad.vehicle.sample_spacing = 0.35;
  REQUIRE_THROWS_WITH(bad.validate(), Catch::StartsWith("NearestFrontierOptions.vehicle.sample_spacing must be <= 0.3"));
  REQUIRE_THROWS_WITH(real::searchNearestFrontier(GridMap(o.vehicle.bounds, 0.3), Vec3(std::nan(""), 0, 0),
                                                  {Vec3(1, 1, 1)}, o),
                      Catch::StartsWith("searchNearestFrontier start_W"));
}
