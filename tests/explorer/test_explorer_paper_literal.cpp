// docs/paper-literal.yaml: the options file that turns the library's departures from the paper
// back to the paper's rules where a run can do without them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <real/explorer.hpp>
#include <real/io/options_yaml.hpp>

#include "toy_host.hpp"

using real::ExplorerMode;
using real::Vec3;
using real::test::Box;
using real::test::ToyHost;
using real::test::ToyWorld;

namespace {

const std::string kPaperLiteral = std::string(REAL_SOURCE_DIR) + "/docs/paper-literal.yaml";

/// Over the local trajectories handed out to a moving vehicle (faster than 0.3 m/s at the
/// plan), the largest difference [rad] between the yaw and the velocity heading where the
/// vehicle moves faster than 0.3 m/s, and how many such samples (every 0.05 s) there were.
/// Steps from rest are left out: there the yaw turns smoothly from where the vehicle faces
/// to the step's heading within yaw_rate_max (III.D) whatever the heading mode.
std::pair<double, int> yawOffVelocityInFlight(const ToyHost& host) {
  double worst = 0.0;
  int moving = 0;
  for (const real::test::PlanRecord& p : host.plans) {
    if (p.result.mode != ExplorerMode::Local || p.trajectory.empty() || p.state.v_W.norm() < 0.3) continue;
    for (double t = p.trajectory.startTime(); t <= p.trajectory.endTime(); t += 0.05) {
      const real::FlatState s = p.trajectory.sample(t);
      if (s.v_W.head<2>().norm() < 0.3) continue;
      ++moving;
      worst = std::max(worst, std::abs(real::wrapAngle(s.yaw - std::atan2(s.v_W.y(), s.v_W.x()))));
    }
  }
  return {worst, moving};
}

}  // namespace

TEST_CASE("docs/paper-literal.yaml sets the paper's rules and nothing else", "[explorer][io]") {
  real::ExplorerOptions defaults;
  defaults.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(12, 6, 3)};
  real::ExplorerOptions literal = real::loadExplorerOptions(kPaperLiteral, defaults);
  CHECK(literal.heading == real::HeadingMode::FollowVelocity);  // III.D
  CHECK_FALSE(literal.new_frontier_unknown_only);               // III.B's F_new as written
  CHECK_FALSE(literal.resume_after_correction);
  CHECK(literal.small_cluster_min_unknown == 0);  // every cluster of min_cluster_size is a target
  CHECK(defaults.small_cluster_min_unknown > 0);
  // Everything else is the library's default.
  literal.small_cluster_min_unknown = defaults.small_cluster_min_unknown;
  literal.heading = defaults.heading;
  literal.new_frontier_unknown_only = defaults.new_frontier_unknown_only;
  literal.resume_after_correction = defaults.resume_after_correction;
  CHECK(real::dumpExplorerOptions(literal) == real::dumpExplorerOptions(defaults));
}

TEST_CASE("With docs/paper-literal.yaml every local step's yaw follows its velocity, as eq. 4 has it",
          "[explorer]") {
  // A room with a pillar, explored twice: with the file the yaw of every local step planned in
  // flight is the velocity heading (to within 0.05 rad) wherever the vehicle moves (III.D);
  // with the defaults the camera leads on its own profile, and somewhere far off the velocity.
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(12, 6, 3)}, {Box{Vec3(5.5, 2.5, 0), Vec3(6.5, 3.5, 3)}}};
  const real::ExplorerOptions toy = real::test::toyOptions(world.room);
  for (const bool literal : {true, false}) {
    INFO((literal ? "paper-literal" : "defaults"));
    real::Explorer explorer(literal ? real::loadExplorerOptions(kPaperLiteral, toy) : toy);
    ToyHost host{world, explorer};
    host.run(real::test::restAt(Vec3(2, 3, 1.5)), 120.0);
    REQUIRE(host.plans.size() > 10);
    const auto [worst, moving] = yawOffVelocityInFlight(host);
    INFO(moving << " samples in flight, the yaw at most " << worst << " rad off the velocity heading");
    CHECK(moving > 100);
    if (literal) {
      CHECK(worst < 0.05);  // 0.024 rad measured
    } else {
      CHECK(worst > 0.3);   // 0.67 rad measured
    }
    CHECK(host.min_clearance >= explorer.options().vehicle_radius - 1e-6);
  }
}
