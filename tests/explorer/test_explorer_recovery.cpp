// The Explorer's recoveries: what happens when the map changes under a vehicle at rest.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <real/explorer.hpp>
#include <real/planning/escape.hpp>

#include "toy_host.hpp"

using real::ExplorerMode;
using real::PlanStatus;
using real::Vec3;
using real::VoxelIndex;
using real::test::ToyHost;
using real::test::ToyWorld;

TEST_CASE("A voxel turning occupied inside the ball of a vehicle at rest leads to an escape, not Finished",
          "[explorer][escape]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, {}};
  real::ExplorerOptions o;
  o.bounds = world.room;
  o.v_max = 1.0;
  o.camera = real::PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 48, 36, 6.0);
  o.map.clear_no_return = true;
  real::Explorer explorer(o);
  ToyHost host{world, explorer};
  real::FlatState s;
  s.p_W = Vec3(3.05, 3.05, 1.35);
  // Fly the start-up turn in place only: stop just before its end.
  host.run(s, 0.05);
  REQUIRE(host.plans.size() == 1);
  REQUIRE(host.plans[0].result.mode == ExplorerMode::Startup);
  const double t_end = host.plans[0].result.next_plan_time;
  host.run(explorer.trajectory().sample(0.1), t_end - 0.2);
  REQUIRE(explorer.mode() == ExplorerMode::Startup);
  real::FlatState rest = explorer.trajectory().sample(t_end);
  rest.time = t_end;
  REQUIRE(explorer.map().isSphereFree(rest.p_W, o.vehicle_radius));

  // A return lands in voxel (11, 10, 4) (x 3.3..3.6), 0.25 m from the vehicle: inside its 0.4 m
  // ball. Repeated until the map calls it occupied (as a wall end seen again would).
  const VoxelIndex v(11, 10, 4);
  const Vec3 hit = explorer.map().centerOf(v);
  for (int k = 0; k < 20 && explorer.map().occupancy(v) != real::Occupancy::Occupied; ++k) {
    explorer.integrate(std::vector<Vec3>{hit}, rest.p_W, t_end - 0.1 + 0.001 * k);
  }
  REQUIRE(explorer.map().occupancy(v) == real::Occupancy::Occupied);
  REQUIRE_FALSE(explorer.map().isSphereFree(rest.p_W, o.vehicle_radius));
  const double c0 = real::clearanceAt(explorer.map(), rest.p_W, o.vehicle_radius);

  const real::PlanResult r = explorer.plan(rest);
  // Without the escape the plan found no clear entry, no graph node joinable from here, and
  // reported Finished with frontier left all around.
  REQUIRE(r.status == PlanStatus::NewTrajectory);
  REQUIRE(r.mode == ExplorerMode::Local);
  REQUIRE(explorer.diagnostics().escapes == 1);
  const real::Trajectory& t = explorer.trajectory();
  REQUIRE((t.sample(t.startTime()).p_W - rest.p_W).norm() < 1e-9);
  REQUIRE((t.sample(t.endTime()).p_W - rest.p_W).norm() >= real::EscapeOptions{}.step - 1e-9);  // it moves
  // The escape keeps at least the start's clearance all along and ends with the ball free.
  for (int k = 0; k <= 200; ++k) {
    const Vec3 p = t.sample(t.startTime() + (t.endTime() - t.startTime()) * k / 200.0).p_W;
    REQUIRE(real::clearanceAt(explorer.map(), p, 1.0) >= 0.999 * c0 - 1e-9);
  }
  REQUIRE(explorer.map().isSphereFree(t.sample(t.endTime()).p_W, o.vehicle_radius));
}
