#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>

#include "bits.hpp"

#include "real/map/grid_map.hpp"
#include "real/sim/collision.hpp"
#include "real/sim/ground_truth.hpp"
#include "real/sim/metrics.hpp"
#include "real/sim/pose_estimator.hpp"
#include "real/sim/vehicle.hpp"
#include "real/sim/world_builder.hpp"

using real::Aabb;
using real::FlatState;
using real::Vec3;
using namespace real::sim;
using real::test::bits;

namespace {

struct RunOutput {
  Metrics metrics;
  std::vector<Pose4> estimates;
  std::size_t collisions_checked = 0;
};

// The dynamic half of a simulation, scripted: a 12 x 12 m walled room with a pillar, a vehicle
// flying 1.25 laps around the pillar with lag, ground-truth collision checks of the flown path,
// the drifting estimator (loop closures through the collision checker's line of sight), a map
// that "observes" the ground truth around the *estimated* pose, and the metrics.
RunOutput run(std::uint64_t seed) {
  World world;
  const Aabb interior{Vec3(0, 0, 0), Vec3(12, 12, 3)};
  addClosedRoom(world, interior, 0.3);
  addBox(world, Vec3(6, 6, 1.5), Vec3(4, 4, 3), 0.2, "pillar");
  const CollisionChecker checker(world);
  const GroundTruth truth(world, interior, Vec3(2, 2, 1.5));
  real::GridMap map(interior, truth.options().resolution);
  MetricsRecorder metrics(truth.explorableVolume());

  VehicleOptions vo;
  vo.tracking = VehicleOptions::Tracking::FirstOrderLag;
  VehicleState start;
  start.p_W = Vec3(2, 2, 1.5);
  Vehicle vehicle(start, vo);
  const double side = 8.0, v = 1.5, lap = 4 * side / v;
  vehicle.follow([&](double t) {
    FlatState s;
    const double u = std::fmod(t, lap) / lap * 4.0;  // side index + fraction
    const int k = static_cast<int>(u);
    const double f = u - k;
    const Vec3 corners[5] = {Vec3(2, 2, 1.5), Vec3(10, 2, 1.5), Vec3(10, 10, 1.5), Vec3(2, 10, 1.5), Vec3(2, 2, 1.5)};
    s.p_W = corners[k] + f * (corners[k + 1] - corners[k]);
    s.v_W = (corners[k + 1] - corners[k]) / side * v;
    s.yaw = real::wrapAngle(M_PI / 2 * k);
    s.time = t;
    return s;
  });
  PoseEstimator estimator(Pose4{start.p_W, 0.0}, 0.0, seed, {},
                          [&](const Vec3& a, const Vec3& b) { return checker.lineOfSight(a, b); });
  RunOutput out;
  for (int frame = 1; frame <= static_cast<int>(1.25 * lap * 10); ++frame) {  // 10 Hz
    const double t = frame * 0.1;
    std::vector<VehicleState> trace{vehicle.state()};
    vehicle.advanceTo(t, &trace);
    std::vector<Vec3> path;
    std::vector<double> times;
    for (const auto& s : trace) {
      path.push_back(s.p_W);
      times.push_back(s.time);
    }
    out.collisions_checked += path.size();
    if (checker.checkPath(path, times).status == CollisionStatus::Collision) metrics.recordCollision(t);
    const auto update = estimator.update(t, Pose4{vehicle.state().p_W, vehicle.state().yaw});
    if (update.loop) metrics.recordLoopClosure(t);
    out.estimates.push_back(update.estimate);
    // "Sensor": label the voxels within 3 m of the estimated position with the truth found at
    // the same offset from the true position, so drift shifts what is written.
    const Vec3 drift = update.estimate.p_W - vehicle.state().p_W;
    for (const auto* set : {&truth.explorableFree(), &truth.explorableOccupied()}) {
      for (const auto& voxel : *set) {
        const Vec3 c = map.centerOf(voxel);
        if ((c - vehicle.state().p_W).norm() > 3.0) continue;
        map.set(map.voxelOf(c + drift), truth.truth(voxel) == VoxelTruth::Free ? real::Occupancy::Free
                                                                             : real::Occupancy::Occupied);
      }
    }
    if (frame % 10 == 0) {
      const Coverage c = truth.coverage(map);
      metrics.recordCoverage(t, c.coverage, c.explored_volume_m3);
    }
    metrics.recordPose(t, vehicle.state().p_W, update.estimate.p_W);
    metrics.recordPathLength(t, vehicle.pathLength());
    metrics.recordPlanning("local", static_cast<double>(frame % 7));
  }
  out.metrics = metrics.summary(1.25 * lap);
  return out;
}

void requireIdentical(const RunOutput& a, const RunOutput& b) {
  const Metrics &x = a.metrics, &y = b.metrics;
  REQUIRE(bits(x.coverage) == bits(y.coverage));
  REQUIRE(bits(x.explored_volume_m3) == bits(y.explored_volume_m3));
  REQUIRE(bits(x.explorable_volume_m3) == bits(y.explorable_volume_m3));
  REQUIRE(bits(x.path_length_m) == bits(y.path_length_m));
  REQUIRE(bits(x.mean_speed_mps) == bits(y.mean_speed_mps));
  REQUIRE(bits(*x.pose_rmse_m) == bits(*y.pose_rmse_m));
  REQUIRE(x.t90_s.has_value() == y.t90_s.has_value());
  if (x.t90_s) REQUIRE(bits(*x.t90_s) == bits(*y.t90_s));
  REQUIRE(x.loop_closures == y.loop_closures);
  REQUIRE(x.collisions == y.collisions);
  REQUIRE(bits(x.planning_latency.at("local").p99_ms) == bits(y.planning_latency.at("local").p99_ms));
  REQUIRE(a.estimates.size() == b.estimates.size());
  for (std::size_t i = 0; i < a.estimates.size(); ++i) {
    for (int k = 0; k < 3; ++k) REQUIRE(bits(a.estimates[i].p_W(k)) == bits(b.estimates[i].p_W(k)));
    REQUIRE(bits(a.estimates[i].yaw) == bits(b.estimates[i].yaw));
  }
}

}  // namespace

TEST_CASE("Same world, options and seed give bit-identical metrics", "[sim][determinism]") {
  const RunOutput a = run(42), b = run(42), c = run(43);
  // The scripted run exercises every part: it closes loops and never touches the room.
  CHECK(a.metrics.loop_closures > 0);
  CHECK(a.metrics.collisions == 0);
  CHECK(a.metrics.coverage > 0.5);
  requireIdentical(a, b);
  // A different seed drifts differently (so the comparison above is not vacuous).
  CHECK(bits(*a.metrics.pose_rmse_m) != bits(*c.metrics.pose_rmse_m));
}
