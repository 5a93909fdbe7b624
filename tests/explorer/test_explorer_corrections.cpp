// Explorer::correctPoses: the graph's nodes move, and the map follows them (MapReanchorOptions).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <tuple>
#include <vector>

#include <real/explorer.hpp>
#include <real/map/frontier.hpp>
#include <real/planning/escape.hpp>

#include "toy_host.hpp"

using real::Occupancy;
using real::Vec3;

namespace {

/// Returns of a wall at x = 6.07 (y in [2, 7], z in [0.5, 2.5]), every 5 cm, offset from the
/// voxel faces.
std::vector<Vec3> wallPoints() {
  std::vector<Vec3> points;
  for (double y = 2.013; y <= 7.0; y += 0.05) {
    for (double z = 0.517; z <= 2.5; z += 0.05) points.emplace_back(6.07, y, z);
  }
  return points;
}

/// An Explorer that has planned once at (2.07, 4.53, 1.46) (so node 0 exists) and then seen
/// the wall from there.
real::Explorer explorerWithWall(bool reanchor) {
  real::ExplorerOptions o = real::test::toyOptions(real::Aabb{Vec3(0, 0, 0), Vec3(12, 9, 3)});
  o.reanchor.enabled = reanchor;
  real::Explorer explorer(o);
  explorer.plan(real::test::restAt(Vec3(2.07, 4.53, 1.46)));
  REQUIRE(explorer.graph().size() == 1);
  explorer.integrate(wallPoints(), Vec3(2.07, 4.53, 1.46), 0.1);
  REQUIRE(explorer.map().occupancyAt(Vec3(6.07, 4.5, 1.5)) == Occupancy::Occupied);
  return explorer;
}

real::NodePoseCorrection shifted(double dx) { return {0, Vec3(2.07 + dx, 4.53, 1.46), 0.0}; }

/// The host's past-pose correction for a drift of dx in +x found by a loop closure: every past
/// pose moves by dx.
real::PastPoseCorrection pastShift(double dx) {
  return [dx](double, const Eigen::Isometry3d& T_WB) { return Eigen::Translation3d(dx, 0.0, 0.0) * T_WB; };
}

}  // namespace

TEST_CASE("A pose correction carries the map with the anchor its frames were filed under",
          "[explorer][reanchor]") {
  real::Explorer explorer = explorerWithWall(true);
  // The estimator finds the vehicle was 0.6 m (two voxels) further in +x: so was the wall.
  explorer.correctPoses({shifted(0.6)}, pastShift(0.6));
  CHECK(explorer.graph().node(0).p_W.x() == Approx(2.67));
  CHECK(explorer.diagnostics().reanchors == 1);
  CHECK(explorer.map().occupancyAt(Vec3(6.67, 4.5, 1.5)) == Occupancy::Occupied);
  CHECK(explorer.map().occupancyAt(Vec3(6.07, 4.5, 1.5)) == Occupancy::Free);
  // The frontier follows the map: F_map equals eq. (1) evaluated on every voxel of the new map.
  std::set<std::tuple<int, int, int>> kept, reference;
  for (const Vec3& c : explorer.frontierCells()) {
    const real::VoxelIndex v = explorer.map().voxelOf(c);
    kept.insert({v.x(), v.y(), v.z()});
  }
  for (const real::VoxelIndex& v : real::bruteForceFrontier(explorer.map())) reference.insert({v.x(), v.y(), v.z()});
  CHECK(reference.size() > 50);
  CHECK(kept == reference);
}

TEST_CASE("A correction below min_shift is kept and applied with the next one", "[explorer][reanchor]") {
  real::Explorer explorer = explorerWithWall(true);
  explorer.correctPoses({shifted(0.05)}, pastShift(0.05));  // below the default 0.1 m: map left alone
  CHECK(explorer.diagnostics().reanchors == 0);
  CHECK(explorer.map().occupancyAt(Vec3(6.07, 4.5, 1.5)) == Occupancy::Occupied);
  explorer.correctPoses({shifted(0.6)}, pastShift(0.55));  // the whole 0.6 m is applied, not 0.55
  CHECK(explorer.diagnostics().reanchors == 1);
  CHECK(explorer.map().occupancyAt(Vec3(6.67, 4.5, 1.5)) == Occupancy::Occupied);
  CHECK(explorer.map().occupancyAt(Vec3(6.07, 4.5, 1.5)) == Occupancy::Free);
}

TEST_CASE("With re-anchoring off, or no past-pose correction, a correction moves only the graph",
          "[explorer][reanchor]") {
  for (const bool enabled : {false, true}) {
    INFO("reanchor.enabled " << enabled);
    real::Explorer explorer = explorerWithWall(enabled);
    const std::size_t known = explorer.map().knownCount();
    if (enabled) explorer.correctPoses({shifted(0.6)});  // the host gives no past correction
    else explorer.correctPoses({shifted(0.6)}, pastShift(0.6));
    CHECK(explorer.graph().node(0).p_W.x() == Approx(2.67));
    CHECK(explorer.diagnostics().reanchors == 0);
    CHECK(explorer.map().occupancyAt(Vec3(6.07, 4.5, 1.5)) == Occupancy::Occupied);
    CHECK(explorer.map().knownCount() == known);
  }
}

TEST_CASE("A bad correction is refused by name and changes neither graph nor map", "[explorer][reanchor]") {
  real::Explorer explorer = explorerWithWall(true);
  const std::size_t known = explorer.map().knownCount();
  REQUIRE_THROWS_WITH(explorer.correctPoses({shifted(0.6), {7, Vec3(1, 1, 1), 0.0}}, pastShift(0.6)),
                      Catch::Contains("NodePoseCorrection.index"));
  real::NodePoseCorrection nan = shifted(0.6);
  nan.p_W.y() = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(explorer.correctPoses({nan}, pastShift(0.6)), Catch::Contains("NodePoseCorrection.p_W of node 0"));
  const real::PastPoseCorrection broken = [](double, const Eigen::Isometry3d& T) {
    return Eigen::Translation3d(std::numeric_limits<double>::infinity(), 0.0, 0.0) * T;
  };
  REQUIRE_THROWS_WITH(explorer.correctPoses({shifted(0.6)}, broken),
                      Catch::Contains("past-pose correction returned a non-finite pose"));
  const real::PastPoseCorrection scaling = [](double, const Eigen::Isometry3d& T) {
    Eigen::Isometry3d S = T;
    S.linear() *= 1.5;
    return S;
  };
  REQUIRE_THROWS_WITH(explorer.correctPoses({shifted(0.6)}, scaling),
                      Catch::Contains("past-pose correction returned a non-rigid pose"));
  CHECK(explorer.graph().node(0).p_W.x() == Approx(2.07));
  CHECK(explorer.diagnostics().reanchors == 0);
  CHECK(explorer.map().occupancyAt(Vec3(6.07, 4.5, 1.5)) == Occupancy::Occupied);
  CHECK(explorer.map().knownCount() == known);
}

TEST_CASE("A correction that puts a vehicle turning in place against a wall moves it out before any turn",
          "[explorer][reanchor][escape]") {
  // Under drift a hovering vehicle's estimate jumps at a loop closure while the map of older
  // frames stays: the vehicle turning in place at (4.9, 4.53) learns it is 0.85 m nearer the wall
  // at x = 6.0 than it thought, its 0.4 m ball no longer free. Turning on there is turning blind
  // where the map says the vehicle touches the wall; the plan moves it away first, never nearer.
  real::ExplorerOptions o = real::test::toyOptions(real::Aabb{Vec3(0, 0, 0), Vec3(12, 9, 3)});
  real::Explorer explorer(o);
  const Vec3 start(4.9, 4.53, 1.46);
  const real::PlanResult spin = explorer.plan(real::test::restAt(start));
  REQUIRE(spin.mode == real::ExplorerMode::Startup);  // the start-up turn in place
  explorer.integrate(wallPoints(), start, 0.1);
  REQUIRE(explorer.map().occupancyAt(Vec3(6.07, 4.5, 1.5)) == Occupancy::Occupied);
  real::FlatState s = explorer.trajectory().sample(1.0);
  s.time = 1.0;
  REQUIRE(s.v_W.norm() < 1e-9);
  REQUIRE(std::abs(s.yaw_rate) > 0.1);  // mid-turn
  REQUIRE(explorer.map().isSphereFree(s.p_W, o.vehicle_radius));

  explorer.correctPoses({{0, start, 0.0}});  // the graph's node stays where it was seen
  s.p_W.x() += 0.85;
  const double c0 = real::clearanceAt(explorer.map(), s.p_W, 1.0);
  REQUIRE(c0 < o.vehicle_radius);
  const real::PlanResult r = explorer.plan(s);
  REQUIRE(r.status == real::PlanStatus::NewTrajectory);
  const real::Trajectory& t = explorer.trajectory();
  REQUIRE((t.sample(t.startTime()).p_W - s.p_W).norm() < 1e-9);
  REQUIRE((t.sample(t.endTime()).p_W - s.p_W).norm() >= real::EscapeOptions{}.step - 1e-9);  // it moves
  CHECK(explorer.diagnostics().escapes == 1);
  // Never nearer the wall than where the correction put it, and free at the end.
  for (int k = 0; k <= 200; ++k) {
    const Vec3 p = t.sample(t.startTime() + (t.endTime() - t.startTime()) * k / 200.0).p_W;
    REQUIRE(real::clearanceAt(explorer.map(), p, 1.0) >= 0.999 * c0 - 1e-9);
  }
  CHECK(explorer.map().isSphereFree(t.sample(t.endTime()).p_W, o.vehicle_radius));
}
