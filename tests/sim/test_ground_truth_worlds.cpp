#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "shared_worlds.hpp"

#include "real/sim/builtin_worlds.hpp"
#include "real/sim/collision.hpp"
#include "real/sim/ground_truth.hpp"
#include "real/sim/scenario.hpp"

using real::Vec3;
using real::VoxelIndex;
using namespace real::sim;

namespace {

// Reference check of the voxelisation against FCL's point-to-triangle distance d from each
// voxel centre: d < res / 2 puts a surface point inside the inscribed ball, hence in the open
// cube (Occupied); d > res * sqrt(3) / 2 keeps every surface out of the closed cube (Free).
// Between the two radii the distance does not decide, so those voxels are not compared.
void checkAgainstDistance(const World& world, const GroundTruth& gt) {
  const CollisionChecker checker(world);
  const double res = gt.options().resolution;
  const real::Aabb& V = gt.bounds();
  const VoxelIndex lo = ((V.min / res).array() - 0.5).ceil().cast<int>().matrix();
  const VoxelIndex hi = ((V.max / res).array() - 0.5).floor().cast<int>().matrix();
  std::size_t occupied = 0, free = 0;
  // Every 3rd voxel per axis keeps the FCL queries to a few thousand.
  for (int z = lo.z(); z <= hi.z(); z += 3) {
    for (int y = lo.y(); y <= hi.y(); y += 3) {
      for (int x = lo.x(); x <= hi.x(); x += 3) {
        const VoxelIndex v(x, y, z);
        const double d = checker.distance((v.cast<double>().array() + 0.5).matrix() * res);
        if (d < 0.5 * res - 1e-9) {
          REQUIRE(gt.truth(v) == VoxelTruth::Occupied);
          ++occupied;
        } else if (d > 0.5 * std::sqrt(3.0) * res + 1e-9) {
          REQUIRE(gt.truth(v) == VoxelTruth::Free);
          ++free;
        }
      }
    }
  }
  CHECK(occupied > 50);  // both kinds were compared
  CHECK(free > 500);
}

}  // namespace

TEST_CASE("Every cell of the built-in maze is explorable and the voxels agree with FCL", "[sim][ground_truth]") {
  const BuiltinWorld maze = builtinMaze(3);
  const Scenario& s = maze.scenario;
  GroundTruthOptions o;
  o.resolution = s.resolution;
  o.clearance = 0.3;
  const GroundTruth gt(maze.world, s.bounds, s.start_p_W, o);
  REQUIRE(gt.status() == GroundTruthStatus::Ok);
  // A perfect maze connects every cell: each 4 m cell's centre at 1.5 m height is explorable.
  std::size_t cells = 0;
  for (double x = 2.0; x < s.bounds.max.x(); x += 4.0) {
    for (double y = 2.0; y < s.bounds.max.y(); y += 4.0) {
      const VoxelIndex v = (Vec3(x, y, 1.5) / o.resolution).array().floor().cast<int>().matrix();
      CHECK(std::binary_search(gt.explorableFree().begin(), gt.explorableFree().end(), v,
                               [](const VoxelIndex& a, const VoxelIndex& b) {
                                 return std::tie(a.z(), a.y(), a.x()) < std::tie(b.z(), b.y(), b.x());
                               }));
      ++cells;
    }
  }
  CHECK(cells == 42);
  // Its ground plane lies exactly on z = 0, a voxel face: the bottom layer is Boundary.
  CHECK(gt.truth(VoxelIndex(6, 6, 0)) == VoxelTruth::Boundary);
  // Explorable volume is below V's and above V minus the walls' footprint (at most 1/4 of V for
  // 0.4 m walls on a 4 m grid, counted generously).
  CHECK(gt.explorableVolume() < s.bounds.volume());
  CHECK(gt.explorableVolume() > 0.6 * s.bounds.volume());
  checkAgainstDistance(maze.world, gt);
}

TEST_CASE("Small maze ground truth agrees with FCL distances", "[sim][ground_truth]") {
  if (!real::sim::test::haveWorld("small_maze", {"scenario.yaml", "small_maze.world", "models"})) return;
  const Scenario s = loadScenario((real::sim::test::sharedWorlds() / "small_maze" / "scenario.yaml").string());
  const World world = loadScenarioWorld(s);
  GroundTruthOptions o;
  o.resolution = s.resolution;
  const GroundTruth gt(world, s.bounds, s.start_p_W, o);
  REQUIRE(gt.status() == GroundTruthStatus::Ok);
  // The ground is a 0.1 m box centred on z = 0: its top at z = 0.05 cuts the bottom layer.
  CHECK(gt.truth(VoxelIndex(6, 6, 0)) == VoxelTruth::Occupied);
  CHECK(gt.truth(VoxelIndex(6, 6, 1)) == VoxelTruth::Free);
  CHECK(gt.explorableVolume() > 0.5 * s.bounds.volume());
  checkAgainstDistance(world, gt);
}
