// A camera that sees less than two Peacock steps ahead (depth cameras of the D435 class see
// 3-5 m indoors): the steps are shortened to fit, and exploration still covers the world.
#include <catch2/catch.hpp>

#include <cmath>

#include <real/explorer.hpp>

#include "toy_host.hpp"

using real::Vec3;
using real::test::ToyHost;
using real::test::ToyWorld;

namespace {

real::ExplorerOptions withRange(const real::Aabb& room, double range) {
  real::ExplorerOptions o = real::test::toyOptions(room);
  o.max_range = range;
  o.camera.max_range = range;
  return o;
}

}  // namespace

TEST_CASE("The Peacock step flown fits two steps and the vehicle in the camera's range", "[explorer][options]") {
  const real::Aabb room{Vec3(0, 0, 0), Vec3(8, 6, 3)};
  // (r - vehicle_radius - resolution) / 2 with the defaults 0.4 m and 0.3 m.
  for (const auto& [range, step] : {std::pair{3.0, 1.15}, std::pair{4.0, 1.65}, std::pair{6.0, 2.5}, std::pair{8.0, 2.5}}) {
    const real::ExplorerOptions r = withRange(room, range).resolved();
    INFO("range " << range);
    CHECK(r.peacock.trajectory_length == Approx(step).epsilon(1e-12));
    CHECK(r.flight.max_braking_distance == r.peacock.trajectory_length);
    CHECK(r.trajectory_length == 2.5);  // what was asked for stays visible
    CHECK_NOTHROW(real::Explorer(r));   // the resolved options build an Explorer again
  }
  // The camera's own range counts when it is the shorter one.
  real::ExplorerOptions o = real::test::toyOptions(room);
  o.camera.max_range = 4.0;
  CHECK(o.resolved().peacock.trajectory_length == Approx(1.65).epsilon(1e-12));
  // A range that holds no step at all is refused by name.
  CHECK_THROWS_WITH(real::Explorer(withRange(room, 0.7)),
                    Catch::Contains("ExplorerOptions.max_range (with camera.max_range: 0.7 m) leaves no room for a Peacock step") &&
                        Catch::Contains("vehicle_radius + resolution = 0.7 m"));
}

TEST_CASE("A short-range camera explores the room instead of finishing with most of it unknown",
          "[explorer][range]") {
  // With 2.5 m steps and a 3 or 4 m camera every second step ended in unknown space, so no
  // Peacock entry was ever clear; the global planner's only node was the start, each cluster
  // was "reached" there twice and given up, and the Explorer reported Finished with a few
  // percent of the room known (small_maze at 4 m: "complete" after 31 s, 3.8 % known).
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(12, 6, 3)}, {real::test::Box{Vec3(6, 0, 0), Vec3(6.3, 4, 3)}}};
  for (double range : {3.0, 4.0}) {
    real::Explorer explorer(withRange(world.room, range));
    ToyHost host{world, explorer};
    host.run(real::test::restAt(Vec3(2, 2, 1.5)), 900.0);
    const double known = static_cast<double>(explorer.map().knownCount()) * std::pow(explorer.options().resolution, 3);
    INFO("range " << range << " m: finished " << host.finished << " at " << host.plans.back().t << " s, known "
                  << known << " of " << world.room.volume() << " m^3");
    // The wall's interior (0.3 x 4 x 3 m, at most 3.6 m^3 of voxels) is never seen, and the
    // corners the camera misses are few: 0.9 of the room leaves room for both.
    CHECK(host.finished);
    CHECK(known > 0.9 * world.room.volume());
    CHECK(host.min_clearance >= explorer.options().vehicle_radius - 1e-6);
  }
}

TEST_CASE("A fan the shortened step cannot fly says that the range shortened it", "[explorer][options]") {
  // At a 1 m range the step is 0.15 m: with the yaw on the velocity (the paper's eq. 4) even
  // the narrowest fan turns faster than yaw_rate_max, and lengthening trajectory_length, which
  // the Peacock message suggests, cannot help. (The leading yaw has no such limit.)
  real::ExplorerOptions o = withRange(real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)}, 1.0);
  o.heading = real::HeadingMode::FollowVelocity;
  CHECK_THROWS_WITH(real::Explorer(o), Catch::Contains("above yaw_rate_max") &&
                                           Catch::Contains("the step is 0.15 m, not ExplorerOptions.trajectory_length 2.5 m, "
                                                           "to fit the camera range of 1 m"));
}
