// The Explorer's dormant frontier (DormantFrontierOptions) in a whole toy exploration: it only
// ever hides unknown voxels that touch a solid, and exploration still finishes.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <tuple>

#include <real/explorer.hpp>
#include <real/map/frontier.hpp>

#include "toy_host.hpp"

using real::Vec3;
using real::VoxelIndex;
using real::test::Box;
using real::test::ToyHost;
using real::test::ToyWorld;

TEST_CASE("Dormant frontier cells only hide unknown voxels touching a solid", "[explorer][dormant]") {
  // A block whose faces cut the 0.3 m voxels a third of the way in (x, y = 3.4 and 10.6): the
  // voxels its faces run through are labelled free by grazing rays and occupied when looked at
  // straight on, with the block's unknown inside behind them.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(14, 14, 3)}, {Box{Vec3(3.4, 3.4, 0), Vec3(10.6, 10.6, 3)}}};
  real::ExplorerOptions o = real::test::toyOptions(world.room);
  real::Explorer explorer(o);
  ToyHost host{world, explorer};
  const real::OccupancyMap& map = explorer.map();
  const double half_diagonal = 0.5 * std::sqrt(3.0) * map.resolution();
  const VoxelIndex* offsets = real::detail::faceNeighbourOffsets();
  std::size_t plans_with_dormant = 0, hidden = 0;
  // At every plan: dormant = eq. (1) cells that are not in F_map; each unknown voxel they hide
  // must touch the block (its centre within half a voxel diagonal of it).
  host.on_plan = [&](const real::test::PlanRecord&) {
    std::set<std::tuple<int, int, int>> active;
    for (const Vec3& c : explorer.frontierCells()) {
      const VoxelIndex v = map.voxelOf(c);
      active.insert({v.x(), v.y(), v.z()});
    }
    std::size_t dormant = 0;
    for (const VoxelIndex& f : real::bruteForceFrontier(map)) {
      if (active.count({f.x(), f.y(), f.z()}) != 0) continue;
      ++dormant;
      for (int k = 0; k < 6; ++k) {
        const VoxelIndex u = f + offsets[k];
        if (!map.inBounds(u) || map.occupancy(u) != real::Occupancy::Unknown) continue;
        ++hidden;
        const Vec3 c = map.centerOf(u);
        INFO("dormant cell " << map.centerOf(f).transpose() << " hides unknown " << c.transpose());
        CHECK(real::detail::distancePointBox(c, world.solids[0].lo, world.solids[0].hi) <= half_diagonal);
      }
    }
    CHECK(explorer.diagnostics().dormant_cells == dormant);
    plans_with_dormant += dormant > 0 ? 1 : 0;
  };
  host.run(real::test::restAt(Vec3(1.5, 1.5, 1.5), 0.0), 600.0);
  REQUIRE(host.finished);
  CHECK(host.min_clearance >= o.vehicle_radius - 1e-6);
  INFO("plans " << host.plans.size() << ", with dormant cells " << plans_with_dormant << ", unknown voxels hidden (summed) " << hidden);
  CHECK(plans_with_dormant > 0);  // the test sees the mechanism at work
}
