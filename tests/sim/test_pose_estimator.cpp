#include <catch2/catch.hpp>

#include <cmath>

#include "flights.hpp"
#include "real/sim/detail/random.hpp"
#include "real/sim/pose_estimator.hpp"

using real::Vec3;
using real::sim::Pose4;
using real::sim::PoseEstimator;
using real::sim::PoseEstimatorOptions;
using real::sim::test::TimedTruth;

namespace {

// Monte-Carlo tolerance: over N independent seeds the sample variance of a Gaussian has a
// relative standard deviation sqrt(2 / (N - 1)); N = 4000 gives 2.2 %, so 10 % is 4.5 sigma.
constexpr int kSeeds = 4000;
constexpr double kVarianceTolerance = 0.10;

PoseEstimatorOptions noDrift() {
  PoseEstimatorOptions o;
  o.position_noise_per_metre = o.position_noise_per_radian = 0.0;
  o.yaw_noise_per_metre = o.yaw_noise_per_radian = 0.0;
  o.loop_closure = false;
  return o;
}

struct Errors {
  std::vector<double> x, y, z, yaw;
};

// Flies a straight line of `length` along +x in steps of `step` [m], or turns in place by
// `turn` [rad] in steps of `step` [rad]; returns the final estimate's errors over kSeeds seeds.
Errors runMany(const PoseEstimatorOptions& o, double length, double turn, double step) {
  Errors e;
  for (int seed = 0; seed < kSeeds; ++seed) {
    PoseEstimator est(Pose4{}, 0.0, static_cast<std::uint64_t>(seed), o);
    const int n = static_cast<int>(std::round((length > 0 ? length : turn) / step));
    Pose4 truth;
    for (int k = 1; k <= n; ++k) {
      if (length > 0) truth.p_W.x() = k * step; else truth.yaw = real::wrapAngle(k * step);
      est.update(k, truth);
    }
    const Vec3 d = est.estimate().p_W - truth.p_W;
    e.x.push_back(d.x());
    e.y.push_back(d.y());
    e.z.push_back(d.z());
    e.yaw.push_back(real::wrapAngle(est.estimate().yaw - truth.yaw));
  }
  return e;
}

double variance(const std::vector<double>& v) {
  double m = 0.0, s = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  for (double x : v) s += (x - m) * (x - m);
  return s / static_cast<double>(v.size() - 1);
}

double mean(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  return m / static_cast<double>(v.size());
}

}  // namespace

TEST_CASE("One update's drift is the same random draws with every compiler", "[sim][pose_estimator]") {
  // The drift of 1 m at 1 m/sqrt(m) is the first three normals of the seed's sequence, z first
  // (the order the published runs drew them in). Written as Vec3(normal(), normal(), normal())
  // the order was the compiler's: clang's build drifted differently from GCC's.
  PoseEstimatorOptions o = noDrift();
  o.position_noise_per_metre = 1.0;
  PoseEstimator est(Pose4{}, 0.0, 7, o);
  est.update(1.0, Pose4{Vec3(1, 0, 0), 0.0});
  real::sim::detail::Rng rng(7);
  const double z = rng.normal(), y = rng.normal(), x = rng.normal();
  // composePose(identity, motion + dp) adds dp to the true motion: a rounding of the sum only.
  CHECK((est.estimate().p_W - Vec3(1 + x, y, z)).norm() < 1e-12);
}

TEST_CASE("Position drift variance grows linearly with distance at the documented rate", "[sim][pose_estimator]") {
  PoseEstimatorOptions o = noDrift();
  o.position_noise_per_metre = 0.04;
  for (const auto& [length, step] : {std::pair{50.0, 1.0}, std::pair{200.0, 2.0}, std::pair{200.0, 5.0}}) {
    CAPTURE(length, step);
    const Errors e = runMany(o, length, 0.0, step);
    const double expected = 0.04 * 0.04 * length;  // per axis, independent of the step
    CHECK(variance(e.x) == Approx(expected).epsilon(kVarianceTolerance));
    CHECK(variance(e.y) == Approx(expected).epsilon(kVarianceTolerance));
    CHECK(variance(e.z) == Approx(expected).epsilon(kVarianceTolerance));
    // Unbiased: |mean| below 4.5 standard errors.
    CHECK(std::abs(mean(e.x)) < 4.5 * std::sqrt(expected / kSeeds));
    CHECK(e.yaw == std::vector<double>(kSeeds, 0.0));  // no yaw noise configured: none appears
  }
}

TEST_CASE("Yaw rotation drives yaw and position drift at the documented rates", "[sim][pose_estimator]") {
  PoseEstimatorOptions o = noDrift();
  o.position_noise_per_radian = 0.04;
  o.yaw_noise_per_radian = 5e-3;
  const double turn = 20.0;  // [rad] turned in place
  const Errors e = runMany(o, 0.0, turn, 0.1);
  CHECK(variance(e.yaw) == Approx(5e-3 * 5e-3 * turn).epsilon(kVarianceTolerance));
  // In place the estimate's own rotation only rotates the noise: per-axis variance is kept.
  CHECK(variance(e.x) == Approx(0.04 * 0.04 * turn).epsilon(kVarianceTolerance));
  CHECK(variance(e.z) == Approx(0.04 * 0.04 * turn).epsilon(kVarianceTolerance));
}

TEST_CASE("Yaw drift bends later motion as integrated by the estimated heading", "[sim][pose_estimator]") {
  // Only yaw noise per metre: after n steps of h along x, the lateral error is
  // sum_k h sin(e_k) with e_k a random walk of variance s^2 h k, so
  // var(y) = s^2 h^3 sum_{i,j<n} min(i, j) = s^2 h^3 (n-1) n (2n-1) / 6  (-> s^2 L^3 / 3);
  // sin(e) = e to 1e-5 here (e ~ 0.01 rad).
  PoseEstimatorOptions o = noDrift();
  o.yaw_noise_per_metre = 5e-4;
  const double L = 200.0, h = 2.0, n = L / h;
  const Errors e = runMany(o, L, 0.0, h);
  const double s2 = 5e-4 * 5e-4;
  CHECK(variance(e.yaw) == Approx(s2 * L).epsilon(kVarianceTolerance));
  CHECK(variance(e.y) == Approx(s2 * h * h * h * (n - 1) * n * (2 * n - 1) / 6).epsilon(kVarianceTolerance));
  CHECK(variance(e.z) == 0.0);  // yaw does not move z
}

TEST_CASE("Default drift on the reference flight is 1 to 3 m, as documented", "[sim][pose_estimator]") {
  // docs/simulation.md quotes ~1.7 m RMS end error for the 310 m lawnmower reference flight;
  // the issue asks for 1-3 m on a ~300 m flight. 400 seeds estimate the RMS to ~3.5 %.
  // With the defaults (loop closures on, the place-recognition model) the flight closes no
  // loop: neighbouring lines are 2 m apart and flown in opposite directions, lines flown the
  // same way 4 m apart (beyond the model's reach, and the former rule's 1.5 m). So the default
  // is the open-loop drift, the same bit for bit.
  const std::vector<TimedTruth> flight = real::sim::test::lawnmowerFlight();
  const auto endRms = [&](const PoseEstimatorOptions& o) {
    double sum = 0.0;
    std::size_t loops = 0;
    const int seeds = 400;
    for (int seed = 0; seed < seeds; ++seed) {
      PoseEstimator est(flight.front().pose, 0.0, static_cast<std::uint64_t>(seed), o);
      for (std::size_t i = 1; i < flight.size(); ++i) est.update(flight[i].t, flight[i].pose);
      sum += (est.estimate().p_W - flight.back().pose.p_W).squaredNorm();
      loops += est.loopClosures().size();
    }
    return std::make_pair(std::sqrt(sum / seeds), loops);
  };
  PoseEstimatorOptions open;
  open.loop_closure = false;
  const auto [rms, none] = endRms(open);
  CHECK(rms > 1.0);
  CHECK(rms < 3.0);
  const auto [default_rms, loops] = endRms(PoseEstimatorOptions{});
  CHECK(loops == 0);
  CHECK(default_rms == rms);
  CHECK(none == 0);
}

TEST_CASE("Perfect odometry reports the true pose", "[sim][pose_estimator]") {
  PoseEstimatorOptions o;
  o.perfect_odometry = true;
  const auto flight = real::sim::test::squareFlight(10.0, 1.25);
  PoseEstimator est(flight.front().pose, 0.0, 3, o);
  for (std::size_t i = 1; i < flight.size(); ++i) {
    const auto u = est.update(flight[i].t, flight[i].pose);
    REQUIRE(u.estimate.p_W == flight[i].pose.p_W);
    REQUIRE(u.estimate.yaw == flight[i].pose.yaw);
    REQUIRE_FALSE(u.loop);
  }
  CHECK(est.keyframes().size() > 40);  // keyframes are still taken (the graph is there)
  CHECK(est.loopClosures().empty());
}

TEST_CASE("A loop closure lowers the pose error", "[sim][pose_estimator]") {
  // 1.25 laps of a 20 m square: back at the start heading +x after 80 m, the vehicle revisits
  // keyframe 0's place and keeps flying along the first side.
  // The graph's correction is under test, not the recognition: the Always rule closes at the
  // first revisit in every seed.
  const auto flight = real::sim::test::squareFlight(20.0, 1.25);
  double before2 = 0.0, after2 = 0.0, ape2_lc = 0.0, ape2_nolc = 0.0;
  const int seeds = 100;
  for (int seed = 0; seed < seeds; ++seed) {
    PoseEstimatorOptions o;
    o.place_recognition.rule = real::sim::PlaceRecognitionRule::Always;
    PoseEstimator est(flight.front().pose, 0.0, static_cast<std::uint64_t>(seed), o);
    o.loop_closure = false;
    PoseEstimator open(flight.front().pose, 0.0, static_cast<std::uint64_t>(seed), o);
    bool first = true;
    Pose4 previous = flight.front().pose;
    for (std::size_t i = 1; i < flight.size(); ++i) {
      const Pose4& truth = flight[i].pose;
      const Pose4 estimate_before = est.estimate();
      const auto u = est.update(flight[i].t, truth);
      const auto v = open.update(flight[i].t, truth);
      if (!first) {  // the flight after the first closure
        ape2_lc += (u.estimate.p_W - truth.p_W).squaredNorm();
        ape2_nolc += (v.estimate.p_W - truth.p_W).squaredNorm();
      }
      if (u.loop && first) {
        first = false;
        CHECK(u.loop->earlier < 3);  // the start's neighbourhood
        // The error just before the closure (the previous update's) against right after it.
        before2 += (estimate_before.p_W - previous.p_W).squaredNorm();
        after2 += (u.estimate.p_W - truth.p_W).squaredNorm();
        // The reported corrections: every keyframe in id order, the fixed keyframe 0 unmoved,
        // ending with the current keyframe whose corrected pose is the new estimate.
        REQUIRE(u.corrections.size() == est.keyframes().size());
        for (std::size_t c = 0; c < u.corrections.size(); ++c) CHECK(u.corrections[c].id == c);
        CHECK(u.corrections.front().after.p_W == u.corrections.front().before.p_W);
        CHECK(u.corrections.back().after.p_W == u.estimate.p_W);
        // current_correction maps the pre-closure estimate of this keyframe onto the new one.
        const Pose4 mapped = real::sim::composePose(u.current_correction, u.corrections.back().before);
        CHECK((mapped.p_W - u.estimate.p_W).norm() < 1e-9);
        CHECK(std::abs(real::wrapAngle(mapped.yaw - u.estimate.yaw)) < 1e-12);
      }
      previous = truth;
    }
    REQUIRE_FALSE(first);  // every seed closes the loop
    // Loop closures are at least loop_cooldown metres of flight apart.
    const auto& loops = est.loopClosures();
    for (std::size_t k = 1; k < loops.size(); ++k) {
      CHECK(est.keyframes()[loops[k].current].path_length - est.keyframes()[loops[k - 1].current].path_length >=
            o.loop_cooldown);
    }
  }
  const double before = std::sqrt(before2 / seeds), after = std::sqrt(after2 / seeds);
  // Before: ~80 m of default drift (~0.7 m RMS). After: the keyframe is tied to the fixed
  // keyframe 0 by a constraint of 0.05 m per axis (0.09 m 3-D) plus its share of the graph.
  CHECK(after < 0.3 * before);
  CHECK(after < 0.2);
  // The rest of the flight keeps the benefit: its squared APE drops by far more than half.
  CHECK(ape2_lc < 0.25 * ape2_nolc);
}

TEST_CASE("No loop closes without line of sight or with the wrong heading", "[sim][pose_estimator]") {
  // 1.25 laps of a 20 m square revisit the first side; under either rule a wall between the
  // places, or coming back facing the other way, leaves nothing to recognise.
  const auto flight = real::sim::test::squareFlight(20.0, 1.25);
  const auto closures = [&](const PoseEstimatorOptions& o, bool sight, bool backwards) {
    PoseEstimator est(flight.front().pose, 0.0, 1, o, [sight](const Vec3&, const Vec3&) { return sight; });
    for (std::size_t i = 1; i < flight.size(); ++i) {
      Pose4 p = flight[i].pose;
      if (backwards && flight[i].t > 43.0) p.yaw = real::wrapAngle(p.yaw + M_PI);  // from the 4th side on
      est.update(flight[i].t, p);
    }
    return est.loopClosures().size();
  };
  for (const auto rule : {real::sim::PlaceRecognitionRule::Model, real::sim::PlaceRecognitionRule::Always}) {
    PoseEstimatorOptions o;
    o.place_recognition.rule = rule;
    CAPTURE(real::sim::toString(rule));
    CHECK(closures(o, true, false) > 0);  // with sight and the right heading it does close
    CHECK(closures(o, false, false) == 0);
    CHECK(closures(o, true, true) == 0);
  }
}

TEST_CASE("PoseEstimator rejects bad input and keeps its state", "[sim][pose_estimator]") {
  PoseEstimatorOptions bad;
  bad.loop_yaw = -0.1;
  REQUIRE_THROWS_WITH(PoseEstimator(Pose4{}, 0.0, 1, bad), "PoseEstimatorOptions.loop_yaw must be > 0, got -0.1");
  bad = {};
  bad.yaw_noise_per_radian = NAN;
  REQUIRE_THROWS_WITH(PoseEstimator(Pose4{}, 0.0, 1, bad),
                      "PoseEstimatorOptions.yaw_noise_per_radian must be >= 0, got nan");
  PoseEstimator est(Pose4{}, 0.0, 1);
  est.update(1.0, Pose4{Vec3(1, 0, 0), 0.0});
  const Pose4 kept = est.estimate();
  REQUIRE_THROWS_WITH(est.update(0.5, Pose4{Vec3(2, 0, 0), 0.0}),
                      "PoseEstimator::update time 0.5 lies before the previous update at 1");
  REQUIRE_THROWS_WITH(est.update(2.0, Pose4{Vec3(2, 0, NAN), 0.0}),
                      Catch::StartsWith("PoseEstimator::update truth.p_W must be finite"));
  CHECK(est.estimate().p_W == kept.p_W);
  CHECK(est.pathLength() == 1.0);
}

TEST_CASE("Past estimated poses follow the loop closure's correction", "[sim][pose_estimator]") {
  // Planner nodes are made from the estimate at their time; correctPastPose moves them with
  // their keyframe. After the first closure of the 1.25-lap square the corrected history
  // must be much closer to the truth than the history as it was estimated.
  const auto flight = real::sim::test::squareFlight(20.0, 1.25);
  double raw2 = 0.0, fixed2 = 0.0;
  PoseEstimatorOptions o;
  o.place_recognition.rule = real::sim::PlaceRecognitionRule::Always;  // a closure in every seed
  for (int seed = 0; seed < 50; ++seed) {
    PoseEstimator est(flight.front().pose, 0.0, static_cast<std::uint64_t>(seed), o);
    std::vector<std::pair<double, Pose4>> history;
    std::size_t i = 1;
    for (; i < flight.size(); ++i) {
      const auto u = est.update(flight[i].t, flight[i].pose);
      if (!u.loop) {
        history.emplace_back(flight[i].t, u.estimate);
        CHECK(real::sim::correctPastPose(u, flight[i].t, u.estimate).p_W == u.estimate.p_W);  // no loop: as is
        continue;
      }
      // A keyframe's own pre-closure estimate maps onto its corrected one.
      const auto& k = u.corrections[u.corrections.size() / 2];
      CHECK((real::sim::correctPastPose(u, k.time, k.before).p_W - k.after.p_W).norm() < 1e-9);
      for (std::size_t h = 0; h < history.size(); ++h) {
        const Pose4& truth = flight[h + 1].pose;
        raw2 += (history[h].second.p_W - truth.p_W).squaredNorm();
        fixed2 += (real::sim::correctPastPose(u, history[h].first, history[h].second).p_W - truth.p_W).squaredNorm();
      }
      break;
    }
    REQUIRE(i < flight.size());  // the loop closed
  }
  // Uncorrected the history is a random walk from the start; corrected it is pinned at both
  // ends, a Brownian bridge, whose mean squared error over the path is 1/3 of the free walk's
  // (t (T - t) / T against t, averaged). Measured 0.29; 0.45 leaves room for 50 seeds' noise.
  CHECK(fixed2 < 0.45 * raw2);
  CHECK(fixed2 > 0.1 * raw2);  // and not better than a pinned random walk can be
}
