#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "real/sim/metrics.hpp"

using real::Vec3;
using real::sim::Coverage;
using real::sim::Metrics;
using real::sim::MetricsOptions;
using real::sim::MetricsRecorder;
using real::sim::RunRecord;

namespace {

// Reference: sort, then interpolate between the two closest ranks of q / 100 * (n - 1).
double sortedPercentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double rank = q / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

TEST_CASE("Percentiles match a sorted-array reference", "[sim][metrics]") {
  std::mt19937_64 rng(9);
  std::lognormal_distribution<double> latency(1.0, 0.8);  // skewed like planning times
  for (std::size_t n : {1u, 2u, 7u, 100u, 1001u}) {
    std::vector<double> v(n);
    for (double& x : v) x = latency(rng);
    for (double q : {0.0, 1.0, 50.0, 90.0, 99.0, 99.9, 100.0}) {
      CAPTURE(n, q);
      // Same interpolation arithmetic on the same two order statistics: bit-identical.
      REQUIRE(real::sim::percentile(v, q) == sortedPercentile(v, q));
    }
  }
  const std::vector<double> ten{7, 1, 10, 3, 2, 9, 4, 6, 8, 5};
  CHECK(real::sim::percentile(ten, 50) == Approx(5.5).epsilon(1e-15));
  CHECK(real::sim::percentile(ten, 99) == Approx(9.91).epsilon(1e-15));  // rank 8.91: 9 + 0.91
  const auto stats = real::sim::latencyStats(ten);
  CHECK(stats.count == 10);
  CHECK(stats.mean_ms == 5.5);
  CHECK(stats.max_ms == 10.0);
  REQUIRE_THROWS_WITH(real::sim::percentile({}, 50), "percentile of no samples");
  REQUIRE_THROWS_WITH(real::sim::percentile(ten, 101), "percentile q must lie in [0, 100], got 101");
}

TEST_CASE("MetricsRecorder summarises a scripted run", "[sim][metrics]") {
  MetricsRecorder rec(120.0, 10.0);  // the run starts at t = 10 s
  const std::vector<std::pair<double, double>> coverage{{11, 0.2}, {20, 0.5}, {30, 0.89}, {31, 0.9},
                                                        {40, 0.949}, {50, 0.97}, {60, 0.995}};
  for (const auto& [t, c] : coverage) rec.recordCoverage(t, c, 120.0 * c);
  double sq = 0.0;
  for (int k = 0; k < 5; ++k) {
    const Vec3 truth(k, 0, 1), est(k + 0.1 * k, 0.2, 1);
    rec.recordPose(10.0 + k, truth, est);
    sq += (est - truth).squaredNorm();
  }
  rec.recordPathLength(60.0, 75.0);
  rec.recordLoopClosure(30.0);
  rec.recordLoopClosure(45.0);
  rec.recordFinished(61.0);
  rec.recordFinished(62.0);  // only the first report counts
  for (double ms : {5.0, 1.0, 3.0}) rec.recordPlanning("local", ms);
  rec.recordPlanning("global", 40.0);
  rec.recordPlanning("loop_closing", 60.0);

  const auto m = rec.summary(70.0);
  CHECK(*m.exploration_time_s == 51.0);
  CHECK(*m.t90_s == 21.0);  // first sample at or above 0.90, measured from the start
  CHECK(*m.t95_s == 40.0);
  CHECK(*m.t99_s == 50.0);
  CHECK(m.coverage == 0.995);
  CHECK(m.explored_volume_m3 == 120.0 * 0.995);
  CHECK(m.explorable_volume_m3 == 120.0);
  CHECK(m.sim_time_s == 60.0);
  CHECK(m.path_length_m == 75.0);
  CHECK(m.mean_speed_mps == 75.0 / 60.0);
  CHECK(*m.pose_rmse_m == std::sqrt(sq / 5.0));
  CHECK(m.loop_closures == 2);
  CHECK(m.collisions == 0);
  CHECK_FALSE(m.stuck);
  REQUIRE(m.planning_latency.count("local"));
  CHECK(m.planning_latency.at("local").p50_ms == 3.0);

  RunRecord record;
  rec.fill(record, 70.0);
  CHECK(record.outcome == RunRecord::Outcome::Complete);
  CHECK(record.local_planning_ms == std::vector<double>{5.0, 1.0, 3.0});
  CHECK(record.global_planning_ms == std::vector<double>{40.0, 60.0});  // "global" then "loop_closing"
  CHECK(*record.pose_rmse_m == *m.pose_rmse_m);
  rec.recordCollision(65.0);
  rec.fill(record, 70.0);
  CHECK(record.outcome == RunRecord::Outcome::Collision);  // a crash outranks finishing
}

TEST_CASE("Stuck means no coverage progress for 300 s of simulated time", "[sim][metrics]") {
  MetricsRecorder rec(10.0);
  rec.recordCoverage(50.0, 0.3, 3.0);
  rec.recordCoverage(100.0, 0.5, 5.0);  // the last real progress
  // Flicker below min_progress (1e-3) is not progress.
  for (int k = 1; k <= 30; ++k) rec.recordCoverage(100.0 + 10 * k, 0.5 + 0.0009 * (k % 2), 5.0);
  CHECK_FALSE(rec.stuck(399.9));
  CHECK(rec.stuck(400.0));
  RunRecord record;
  rec.fill(record, 400.0);
  CHECK(record.outcome == RunRecord::Outcome::Stuck);
  rec.recordCoverage(401.0, 0.502, 5.02);  // progress again
  CHECK_FALSE(rec.stuck(700.0));
  CHECK(rec.stuck(701.0));
  MetricsRecorder idle(10.0);
  CHECK(idle.stuck(300.0));  // never any coverage: stuck 300 s after the start
  rec.fill(record, 500.0);
  CHECK(record.outcome == RunRecord::Outcome::Timeout);
}

TEST_CASE("A map still learning V is progress while its coverage stalls under drift", "[sim][metrics]") {
  // The small_maze 0.75 m/s case: coverage peaks at 0.876 and then drifts between 0.86 and 0.88
  // while the known fraction still climbs from 0.971 to 0.985.
  MetricsRecorder rec(10.0);
  rec.recordCoverage(600.0, 0.876, 8.76, 0.971);
  for (int k = 1; k <= 30; ++k) {
    const double known = 0.971 + 0.0005 * k;  // below min_progress per sample, above it every 2
    rec.recordCoverage(600.0 + 10 * k, 0.876 - 0.01 * (k % 2), 8.6, known);
  }
  // The last known-fraction progress was at k = 30 (0.986 >= 0.985 + 0.001): t = 900 s.
  CHECK_FALSE(rec.stuck(1199.9));
  CHECK(rec.stuck(1200.0));
  // Without the known fraction the same coverage record is stuck 300 s after t = 600 s.
  MetricsRecorder coverage_only(10.0);
  coverage_only.recordCoverage(600.0, 0.876, 8.76);
  for (int k = 1; k <= 30; ++k) coverage_only.recordCoverage(600.0 + 10 * k, 0.876 - 0.01 * (k % 2), 8.6);
  CHECK(coverage_only.stuck(900.0));
  // A known fraction that stops rising does not keep the run alive, and neither does a
  // coverage that falls and comes back to where it was (each is compared with its own best).
  MetricsRecorder stalled(10.0);
  stalled.recordCoverage(100.0, 0.5, 5.0, 0.6);
  stalled.recordCoverage(200.0, 0.45, 4.5, 0.6);
  stalled.recordCoverage(300.0, 0.5, 5.0, 0.6);
  CHECK(stalled.stuck(400.0));
}

TEST_CASE("A coverage record carries the map's wrong labels into the run record", "[sim][metrics]") {
  MetricsRecorder rec(10.0);
  Coverage c;
  c.total = 200;
  c.known = 180;
  c.correct = 150;
  c.free_as_occupied = 10;
  c.occupied_as_free = 20;
  c.coverage = 0.75;
  c.known_fraction = 0.9;
  c.explored_volume_m3 = 7.5;
  rec.recordCoverage(10.0, c);
  RunRecord record;
  rec.fill(record, 10.0);
  CHECK(record.coverage == 0.75);
  CHECK(record.known_fraction == 0.9);
  CHECK(record.free_as_occupied == 0.05);   // 10 / 200
  CHECK(record.occupied_as_free == 0.1);    // 20 / 200
  // The last record counts: one without the breakdown leaves none.
  rec.recordCoverage(20.0, 0.8, 8.0);
  const Metrics m = rec.summary(20.0);
  CHECK(m.known_fraction == 0.0);
  CHECK(m.free_as_occupied == 0.0);
  CHECK(m.occupied_as_free == 0.0);
}

TEST_CASE("MetricsRecorder rejects bad records", "[sim][metrics]") {
  MetricsOptions bad;
  bad.stuck_time = 0.0;
  REQUIRE_THROWS_WITH(MetricsRecorder(1.0, 0.0, bad), "MetricsOptions.stuck_time must be > 0, got 0");
  MetricsRecorder rec(1.0);
  rec.recordCoverage(5.0, 0.1, 0.1);
  REQUIRE_THROWS_WITH(rec.recordCoverage(4.0, 0.2, 0.2),
                      "MetricsRecorder::recordCoverage t = 4 lies before the previous record at 5");
  REQUIRE_THROWS_WITH(rec.recordCoverage(6.0, 1.5, 0.2),
                      "MetricsRecorder::recordCoverage coverage must lie in [0, 1], got 1.5");
  MetricsRecorder known(1.0);
  known.recordCoverage(5.0, 0.1, 0.1, 0.2);
  REQUIRE_THROWS_WITH(known.recordCoverage(7.0, 0.2, 0.2, 0.1),
                      "MetricsRecorder::recordCoverage known_fraction must lie in [coverage, 1] = [0.2, 1], got 0.1");
  REQUIRE_THROWS_WITH(known.recordCoverage(7.0, 0.2, 0.2, NAN),
                      Catch::StartsWith("MetricsRecorder::recordCoverage known_fraction must lie in"));
  known.recordCoverage(6.0, 0.2, 0.2, 0.3);  // the rejected records stored nothing, not even t = 7
  CHECK(known.summary(6.0).coverage == 0.2);
  REQUIRE_THROWS_WITH(rec.recordPose(6.0, Vec3(NAN, 0, 0), Vec3::Zero()),
                      Catch::StartsWith("MetricsRecorder::recordPose p_true_W must be finite"));
  REQUIRE_THROWS_WITH(rec.summary(4.0), "MetricsRecorder::summary end_time = 4 lies before the last record at 5");
  CHECK(rec.summary(5.0).coverage == 0.1);  // state kept after the rejected calls
}

namespace {

/// A flight along +x with a known value for every motion metric (positions exact quadratics,
/// so the differences over each 0.02 s interval are exact up to rounding):
///   [0, 1] s  hover at (0, 0, 1) (rest from the start: no stop)
///   [1, 3]    accelerate at 0.5 m/s² from rest to 1 m/s
///   [3, 5]    1 m/s
///   [5, 7]    brake at 0.5 m/s² to rest
///   [7, 9]    hover turning pi/2 at pi/4 rad/s
///   [9, 10]   accelerate at 0.5 m/s² again, with the yaw held at pi/2
struct Sample {
  Vec3 p_W;
  double yaw;
};
Sample scriptedMotion(double t) {
  const double kPi = 3.14159265358979323846;
  if (t <= 1.0) return {Vec3(0, 0, 1), 0.0};
  if (t <= 3.0) return {Vec3(0.25 * (t - 1) * (t - 1), 0, 1), 0.0};
  if (t <= 5.0) return {Vec3(1.0 + (t - 3), 0, 1), 0.0};
  if (t <= 7.0) return {Vec3(3.0 + (t - 5) - 0.25 * (t - 5) * (t - 5), 0, 1), 0.0};
  if (t <= 9.0) return {Vec3(4.0, 0, 1), kPi / 4 * (t - 7)};
  return {Vec3(4.0 + 0.25 * (t - 9) * (t - 9), 0, 1), kPi / 2};
}

}  // namespace

TEST_CASE("Motion metrics of a scripted flight have their known values", "[sim][metrics][motion]") {
  const double kPi = 3.14159265358979323846;
  MetricsOptions options;
  options.v_max = 2.0;
  MetricsRecorder rec(1.0, 0.0, options);
  for (int k = 0; k <= 500; ++k) {
    const double t = 0.02 * k;
    const Sample s = scriptedMotion(t);
    rec.recordMotion(t, s.p_W, s.yaw);
  }
  const Metrics m = rec.summary(10.0);
  // Rest: the first second, and 0.3 s at each end of each ramp where 0.5 m/s² x (time from
  // rest) < 0.15 m/s (the intervals are classified by their mean speed, 0.5 x their midpoint
  // from rest: 0.145 m/s at the last rest interval, 0.155 at the first moving one, far from
  // rounding), and the 2 s turn: 1 + 0.3 + 0.3 + 2 + 0.3 s. Only rounding of the interval
  // lengths is left.
  CHECK(m.rest_time_s == Approx(3.9).margin(1e-9));
  CHECK(m.stops == 1);  // the braking; the start at rest and the turn's rest that goes on are none
  CHECK(m.turn_in_place_rad == Approx(kPi / 2).margin(1e-9));
  CHECK(m.max_speed_ratio == Approx(1.0 / 2.0).margin(1e-9));  // 1 m/s against v_max = 2
  CHECK(m.max_yaw_rate == Approx(kPi / 4).margin(1e-9));
  // The second difference of a quadratic is exact: 0.5 m/s² on the ramps; where a ramp meets
  // a constant speed the velocity changes by half as much between midpoints (0.25 m/s²).
  CHECK(m.max_accel == Approx(0.5).margin(1e-9));

  RunRecord record;
  rec.fill(record, 10.0);
  CHECK(record.rest_time_s == m.rest_time_s);
  CHECK(record.stops == 1);
  CHECK(record.turn_in_place_rad == m.turn_in_place_rad);
  CHECK(record.max_speed_ratio == m.max_speed_ratio);
  CHECK(record.max_yaw_rate == m.max_yaw_rate);
  CHECK(record.max_accel == m.max_accel);
}

TEST_CASE("Motion metrics take the short way round at +-pi and see a jump in speed", "[sim][metrics][motion]") {
  // At rest, turning through the wrap from 3.0 rad by 0.01 rad per 0.02 s: 0.3 rad in all at
  // 0.5 rad/s, not 2 pi - 0.01 per step.
  MetricsRecorder rec(1.0);
  for (int k = 0; k <= 30; ++k) rec.recordMotion(0.02 * k, Vec3(1, 2, 3), real::wrapAngle(3.0 + 0.01 * k));
  Metrics m = rec.summary(0.6);
  CHECK(m.turn_in_place_rad == Approx(0.3).margin(1e-9));
  CHECK(m.max_yaw_rate == Approx(0.5).margin(1e-9));
  CHECK(m.stops == 0);
  // Then 1 m/s at once along y: one interval's velocity jumps by 1 m/s over the 0.02 s between
  // the two midpoints (50 m/s², the resolution of a step), and a stop comes only back at rest.
  for (int k = 31; k <= 40; ++k) rec.recordMotion(0.02 * k, Vec3(1, 2 + 0.02 * (k - 30), 3), real::wrapAngle(3.3));
  m = rec.summary(0.8);
  CHECK(m.max_accel == Approx(50.0).epsilon(1e-9));
  CHECK(m.max_speed_ratio == Approx(1.0 / 1.5).epsilon(1e-9));  // MetricsOptions' default v_max
  CHECK(m.stops == 0);
  rec.recordMotion(0.82, Vec3(1, 2.2, 3), real::wrapAngle(3.3));
  CHECK(rec.summary(0.82).stops == 1);
  CHECK(rec.summary(0.82).rest_time_s == Approx(0.62).margin(1e-9));
}

TEST_CASE("Motion metrics of no motion, one pose and repeated times", "[sim][metrics][motion]") {
  MetricsRecorder none(1.0);
  Metrics m = none.summary(5.0);
  CHECK(m.rest_time_s == 0.0);
  CHECK(m.stops == 0);
  CHECK(m.max_speed_ratio == 0.0);
  CHECK(m.max_accel == 0.0);
  MetricsRecorder one(1.0);
  one.recordMotion(0.0, Vec3(1, 1, 1), 0.2);
  CHECK(one.summary(1.0).rest_time_s == 0.0);  // one pose is no interval
  // A record at the same time adds no interval (no time to difference over), whatever its pose.
  one.recordMotion(0.0, Vec3(5, 1, 1), 0.2);
  one.recordMotion(0.1, Vec3(1, 1, 1), 0.2);
  m = one.summary(1.0);
  CHECK(m.rest_time_s == Approx(0.1));
  CHECK(m.max_speed_ratio == 0.0);
}

TEST_CASE("Global plans and arrivals are counted as recorded", "[sim][metrics]") {
  MetricsRecorder rec(1.0);
  rec.recordGlobalPlan(1.0);
  rec.recordGlobalArrival(2.0);
  rec.recordGlobalPlan(3.0);
  rec.recordGlobalPlan(3.0);
  const Metrics m = rec.summary(4.0);
  CHECK(m.global_plans == 3);
  CHECK(m.global_arrivals == 1);
  RunRecord record;
  rec.fill(record, 4.0);
  CHECK(record.global_plans == 3);
  CHECK(record.global_arrivals == 1);
  REQUIRE_THROWS_WITH(rec.recordGlobalArrival(2.5),
                      "MetricsRecorder::recordGlobalArrival t = 2.5 lies before the previous record at 3");
}

TEST_CASE("recordMotion rejects a NaN pose and time going back", "[sim][metrics][motion]") {
  MetricsOptions bad;
  bad.rest_speed = 0.0;
  REQUIRE_THROWS_WITH(MetricsRecorder(1.0, 0.0, bad), "MetricsOptions.rest_speed must be > 0, got 0");
  bad = MetricsOptions{};
  bad.v_max = -1.0;
  REQUIRE_THROWS_WITH(MetricsRecorder(1.0, 0.0, bad), "MetricsOptions.v_max must be > 0, got -1");
  MetricsRecorder rec(1.0);
  rec.recordMotion(1.0, Vec3::Zero(), 0.0);
  REQUIRE_THROWS_WITH(rec.recordMotion(2.0, Vec3(0, NAN, 0), 0.0),
                      "MetricsRecorder::recordMotion p_W must be finite, got (0, nan, 0)");
  REQUIRE_THROWS_WITH(rec.recordMotion(2.0, Vec3::Zero(), NAN),
                      "MetricsRecorder::recordMotion yaw must be finite, got nan");
  REQUIRE_THROWS_WITH(rec.recordMotion(0.5, Vec3::Zero(), 0.0),
                      "MetricsRecorder::recordMotion t = 0.5 lies before the previous record at 1");
  REQUIRE_THROWS_WITH(rec.recordMotion(NAN, Vec3::Zero(), 0.0),
                      "MetricsRecorder::recordMotion t must be finite, got nan");
  // The rejected records stored nothing: the pose and time are still those of t = 1.
  rec.recordMotion(2.0, Vec3(0.1, 0, 0), 0.0);
  const Metrics m = rec.summary(2.0);
  CHECK(m.rest_time_s == Approx(1.0));  // 0.1 m in 1 s is rest
  CHECK(m.max_speed_ratio == Approx(0.1 / 1.5));
  REQUIRE_THROWS_WITH(rec.summary(1.5), "MetricsRecorder::summary end_time = 1.5 lies before the last record at 2");
}
