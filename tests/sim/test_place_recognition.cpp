#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <random>

#include "flights.hpp"
#include "real/sim/depth_camera.hpp"
#include "real/sim/place_recognition.hpp"
#include "real/sim/pose_estimator.hpp"
#include "real/sim/world_builder.hpp"

using real::Vec3;
using real::sim::Pose4;
using real::sim::PoseEstimator;
using real::sim::PoseEstimatorOptions;
using real::sim::PlaceRecognitionOptions;
using real::sim::PlaceRecognitionRule;
using real::sim::PoseUpdate;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Monte-Carlo tolerance of a recall: over N independent seeds the recognised fraction of a
// query with probability p has standard deviation sqrt(p (1 - p) / N); 4.5 of them (a false
// failure once in ~150,000 checks) with N = 4000 is at most 0.036 (p = 0.5).
constexpr int kSeeds = 4000;
double binomialTolerance(double p) { return 4.5 * std::sqrt(p * (1.0 - p) / kSeeds) + 1e-12; }

/// Flies out along +x in 1 m updates (one keyframe each) to x = 12, then is back at the start
/// in one update, turned by `yaw_back`: the last keyframe revisits keyframe 0 at distance 0 and
/// yaw difference yaw_back, 24 m of path later. Returns that last update.
PoseUpdate revisit(PoseEstimator& est, double yaw_back, double t0 = 0.0) {
  double t = t0;
  for (int x = 1; x <= 12; ++x) est.update(t += 1.0, Pose4{Vec3(x, 0, 1), 0.0});
  return est.update(t + 1.0, Pose4{Vec3(0, 0, 1), yaw_back});
}

struct Recall {
  int queries = 0;
  int recognised = 0;
  double probability = -1.0;  ///< the query's (the same for every seed)
};

/// The revisit of `revisit` over kSeeds seeds: how often its query recognised keyframe 0.
Recall recallOver(const PoseEstimatorOptions& o, double yaw_back) {
  Recall r;
  for (int seed = 0; seed < kSeeds; ++seed) {
    PoseEstimator est(Pose4{Vec3(0, 0, 1), 0.0}, 0.0, static_cast<std::uint64_t>(seed), o);
    const PoseUpdate u = revisit(est, yaw_back);
    REQUIRE(u.new_keyframe);
    REQUIRE(u.query);
    REQUIRE(u.query->candidate);
    REQUIRE(u.query->best == 0);
    r.probability = u.query->probability;
    ++r.queries;
    if (u.query->recognised) {
      ++r.recognised;
      REQUIRE(u.loop);  // a recognised query closes the loop, with that keyframe
      CHECK(u.loop->earlier == 0);
      CHECK(u.loop->probability == u.query->probability);
    } else {
      REQUIRE_FALSE(u.loop);
    }
  }
  return r;
}

}  // namespace

TEST_CASE("The recognition probability halves at distance_half and yaw_half and needs overlap",
          "[sim][place_recognition]") {
  PlaceRecognitionOptions o;
  o.recall_matched = 0.7;
  o.distance_half = 1.5;
  o.yaw_half = 0.4;
  o.min_overlap = 0.3;
  const Pose4 a{Vec3(2, 3, 1), 0.2};
  const auto p = [&](const Vec3& offset, double dyaw, double overlap = 1.0) {
    return real::sim::recognitionProbability(o, a, Pose4{a.p_W + offset, a.yaw + dyaw}, overlap);
  };
  CHECK(p(Vec3::Zero(), 0.0) == Approx(0.7));
  CHECK(p(Vec3(0, 1.5, 0), 0.0) == Approx(0.35));
  CHECK(p(Vec3(0.9, 0, 1.2), 0.0) == Approx(0.35));  // 3-D distance 1.5 m
  CHECK(p(Vec3::Zero(), 0.4) == Approx(0.35));
  CHECK(p(Vec3::Zero(), -0.4) == Approx(0.35));
  CHECK(p(Vec3::Zero(), 0.4 + 2 * kPi) == Approx(0.35));  // yaw difference wrapped
  CHECK(p(Vec3(3.0, 0, 0), 0.8) == Approx(0.7 / 256));   // 2^-(4 + 4)
  CHECK(p(Vec3::Zero(), 0.0, 0.3) == Approx(0.7));       // at the least overlap: recognisable
  CHECK(p(Vec3::Zero(), 0.0, 0.2999) == 0.0);
  CHECK(p(Vec3::Zero(), 0.0, 0.0) == 0.0);
}

TEST_CASE("Recall at a matched viewpoint and at a 90 deg yaw difference matches the options over many seeds",
          "[sim][place_recognition]") {
  PoseEstimatorOptions o;
  SECTION("defaults: recall_matched from the same pose, 2^-9 of it turned by 90 deg") {
    const PlaceRecognitionOptions& pr = o.place_recognition;
    const Recall same = recallOver(o, 0.0);
    CHECK(same.probability == pr.recall_matched);
    CHECK(std::abs(static_cast<double>(same.recognised) / same.queries - pr.recall_matched) <=
          binomialTolerance(pr.recall_matched));
    const Recall turned = recallOver(o, kPi / 2);
    const double expected = pr.recall_matched * std::exp2(-std::pow(kPi / 2 / pr.yaw_half, 2));
    CHECK(turned.probability == Approx(expected).epsilon(1e-12));
    CHECK(expected < 0.002);
    CHECK(std::abs(static_cast<double>(turned.recognised) / turned.queries - expected) <= binomialTolerance(expected));
  }
  SECTION("other options: the same formula") {
    o.place_recognition.recall_matched = 0.55;
    o.place_recognition.yaw_half = 1.2;  // 90 deg leaves 2^-1.71 = 0.31 of recall_matched
    const Recall same = recallOver(o, 0.0);
    CHECK(std::abs(static_cast<double>(same.recognised) / same.queries - 0.55) <= binomialTolerance(0.55));
    const double expected = 0.55 * std::exp2(-std::pow(kPi / 2 / 1.2, 2));
    const Recall turned = recallOver(o, kPi / 2);
    CHECK(turned.probability == Approx(expected).epsilon(1e-12));
    CHECK(std::abs(static_cast<double>(turned.recognised) / turned.queries - expected) <= binomialTolerance(expected));
  }
}

TEST_CASE("Place recognition is deterministic for a seed and varies with it", "[sim][place_recognition]") {
  // Three laps of a 6 m square: every side is revisited twice, at matched viewpoints.
  const auto flight = real::sim::test::squareFlight(6.0, 3.0);
  PoseEstimatorOptions o;
  o.place_recognition.recall_matched = 0.5;
  const auto closures = [&](std::uint64_t seed) {
    PoseEstimator est(flight.front().pose, 0.0, seed, o);
    for (std::size_t i = 1; i < flight.size(); ++i) est.update(flight[i].t, flight[i].pose);
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (const auto& l : est.loopClosures()) pairs.emplace_back(l.earlier, l.current);
    return std::make_pair(pairs, est.estimate().p_W);
  };
  const auto a = closures(7), b = closures(7);
  REQUIRE(!a.first.empty());
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);  // bit for bit
  bool differs = false;
  for (std::uint64_t seed = 8; seed < 12 && !differs; ++seed) differs = closures(seed).first != a.first;
  CHECK(differs);
}

TEST_CASE("The recognition draws leave the odometry noise alone", "[sim][place_recognition]") {
  // Without loop closures the estimate is the same whichever rule is chosen, and a Model rule
  // that never recognises (recall 0) draws its chances from its own stream: the estimate is
  // that of an estimator without loop closures, bit for bit.
  const auto flight = real::sim::test::squareFlight(20.0, 1.25);
  const auto run = [&](const PoseEstimatorOptions& o) {
    PoseEstimator est(flight.front().pose, 0.0, 5, o);
    for (std::size_t i = 1; i < flight.size(); ++i) est.update(flight[i].t, flight[i].pose);
    return est;
  };
  PoseEstimatorOptions open;
  open.loop_closure = false;
  PoseEstimatorOptions always = open;
  always.place_recognition.rule = PlaceRecognitionRule::Always;
  PoseEstimatorOptions never;
  never.place_recognition.recall_matched = 0.0;
  const PoseEstimator a = run(open), b = run(always), c = run(never);
  CHECK(a.estimate().p_W == b.estimate().p_W);
  CHECK(a.estimate().p_W == c.estimate().p_W);
  CHECK(a.estimate().yaw == c.estimate().yaw);
  CHECK(c.loopClosures().empty());
  CHECK(run(PoseEstimatorOptions{}).loopClosures().size() > 0);  // the default does close here
}

TEST_CASE("The Always rule closes exactly where the former rule did", "[sim][place_recognition]") {
  // A brute-force reference of the former rule, checked at every keyframe of two laps of a
  // 20 m square with a wall across its first side at x = 12, which hides the revisits that
  // straddle it.
  const auto flight = real::sim::test::squareFlight(20.0, 2.0);
  const real::sim::LineOfSight sight = [](const Vec3& a, const Vec3& b) {
    return !(a.y() < 1.0 && b.y() < 1.0 && (a.x() - 12.0) * (b.x() - 12.0) < 0.0);
  };
  PoseEstimatorOptions o;
  o.place_recognition.rule = PlaceRecognitionRule::Always;
  o.place_recognition.recall_matched = 0.0;  // the Model's options play no part in it
  PoseEstimator est(flight.front().pose, 0.0, 3, o, sight);
  std::optional<double> last_closure_path;
  int closures = 0, hidden_revisits = 0;
  for (std::size_t i = 1; i < flight.size(); ++i) {
    const PoseUpdate u = est.update(flight[i].t, flight[i].pose);
    CHECK_FALSE(u.query);  // the Always rule asks no model
    if (!u.new_keyframe) {
      CHECK_FALSE(u.loop);
      continue;
    }
    const auto& kfs = est.keyframes();
    const real::sim::Keyframe& cur = kfs.back();
    std::optional<std::size_t> expected;
    if (!last_closure_path || cur.path_length - *last_closure_path >= o.loop_cooldown) {
      double best = std::numeric_limits<double>::infinity();
      for (const real::sim::Keyframe& k : kfs) {
        if (cur.path_length - k.path_length < o.loop_min_separation) continue;
        const double d = (k.truth.p_W - cur.truth.p_W).norm();
        const bool near = d <= o.loop_distance && std::abs(real::wrapAngle(k.truth.yaw - cur.truth.yaw)) <= o.loop_yaw;
        if (near && !sight(cur.truth.p_W, k.truth.p_W)) ++hidden_revisits;
        if (near && sight(cur.truth.p_W, k.truth.p_W) && d < best) {
          best = d;
          expected = k.id;
        }
      }
    }
    CAPTURE(cur.id);
    REQUIRE(u.loop.has_value() == expected.has_value());
    if (expected) {
      CHECK(u.loop->earlier == *expected);
      CHECK(u.loop->probability == 1.0);
      last_closure_path = cur.path_length;
      ++closures;
    }
  }
  CHECK(closures > 5);        // the reference was exercised
  CHECK(hidden_revisits > 0);  // and so was the line of sight
}

TEST_CASE("viewOverlap is the shared fraction of the larger view", "[sim][place_recognition]") {
  using real::sim::viewOverlap;
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::int64_t> a, b;
    const int na = static_cast<int>(rng() % 60), nb = static_cast<int>(rng() % 60);
    for (int i = 0; i < na; ++i) a.push_back(static_cast<std::int64_t>(rng() % 100));
    for (int i = 0; i < nb; ++i) b.push_back(static_cast<std::int64_t>(rng() % 100));
    for (auto* v : {&a, &b}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    std::vector<std::int64_t> common;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
    const double expected = a.empty() || b.empty() ? 0.0
                                                   : static_cast<double>(common.size()) /
                                                         static_cast<double>(std::max(a.size(), b.size()));
    CHECK(viewOverlap(a, b) == expected);
    CHECK(viewOverlap(b, a) == expected);
  }
  const std::vector<std::int64_t> v{1, 5, 9, 12};
  CHECK(viewOverlap(v, v) == 1.0);
  CHECK(viewOverlap(v, {}) == 0.0);
  CHECK(viewOverlap(v, {1, 9}) == 0.5);
  CHECK(viewOverlap(v, {2, 3}) == 0.0);
}

TEST_CASE("The ray-cast view sees the same walls from nearby poses and others when turned", "[sim][place_recognition]") {
  // A closed 10 x 8 x 3 m room; the paper's camera (90 x 67.5 deg, r_max 6 m).
  real::sim::World world;
  real::Aabb room;
  room.min = Vec3(0, 0, 0);
  room.max = Vec3(10, 8, 3);
  real::sim::addClosedRoom(world, room, 0.2);
  const real::sim::RayCaster caster(world);
  const real::PinholeCamera camera = real::PinholeCamera::fromFov(kPi / 2, 67.5 * kPi / 180, 160, 120, 6.0);
  const PlaceRecognitionOptions o;
  const real::sim::SceneView view = real::sim::rayCastSceneView(caster, camera, o);
  const Pose4 here{Vec3(5, 4, 1), 0.0};  // facing the wall at x = 10, 5 m away
  const auto at = [&](const Vec3& offset, double yaw) { return view(Pose4{here.p_W + offset, here.yaw + yaw}); };
  const auto keys = at(Vec3::Zero(), 0.0);
  REQUIRE(keys.size() > 50);
  CHECK(std::is_sorted(keys.begin(), keys.end()));
  CHECK(std::adjacent_find(keys.begin(), keys.end()) == keys.end());  // unique
  CHECK(real::sim::viewOverlap(keys, at(Vec3::Zero(), 0.0)) == 1.0);
  // A quarter metre aside or back the camera sees mostly the same voxels (0.88 and 0.80
  // measured): each 0.5 m voxel is hit by several of the 48 x 36 rays, so the sampling itself
  // does not lose the shared view (with 0.3 m voxels and 32 x 24 rays it fell to 0.6).
  CHECK(real::sim::viewOverlap(keys, at(Vec3(0, 0.25, 0), 0.0)) > 0.7);
  CHECK(real::sim::viewOverlap(keys, at(Vec3(-0.25, 0, 0), 0.0)) > 0.7);
  // Turned round it faces the other wall: what both see is floor and ceiling under the
  // camera at most, below the recognisable overlap.
  CHECK(real::sim::viewOverlap(keys, at(Vec3::Zero(), kPi)) < o.min_overlap);
  // Turned by half the field of view: about half the view is shared.
  const double half = real::sim::viewOverlap(keys, at(Vec3::Zero(), kPi / 4));
  CHECK(half > 0.25);
  CHECK(half < 0.75);
  // Nothing within range: an empty view.
  CHECK(view(Pose4{Vec3(50, 50, 50), 0.0}).empty());
}

TEST_CASE("Bad place-recognition options are rejected naming the field", "[sim][place_recognition]") {
  const auto rejects = [](const std::function<void(PlaceRecognitionOptions&)>& edit, const std::string& message) {
    PoseEstimatorOptions o;
    edit(o.place_recognition);
    REQUIRE_THROWS_WITH(PoseEstimator(Pose4{}, 0.0, 1, o), message);
    REQUIRE_THROWS_WITH(o.place_recognition.validate(), message);
  };
  rejects([](auto& p) { p.recall_matched = 1.5; }, "PlaceRecognitionOptions.recall_matched must lie in [0, 1], got 1.5");
  rejects([](auto& p) { p.recall_matched = NAN; }, "PlaceRecognitionOptions.recall_matched must lie in [0, 1], got nan");
  rejects([](auto& p) { p.distance_half = 0.0; }, "PlaceRecognitionOptions.distance_half must be > 0, got 0");
  rejects([](auto& p) { p.yaw_half = -0.5; }, "PlaceRecognitionOptions.yaw_half must be > 0, got -0.5");
  rejects([](auto& p) { p.min_overlap = -0.1; }, "PlaceRecognitionOptions.min_overlap must lie in [0, 1], got -0.1");
  rejects([](auto& p) { p.view_columns = 0; }, "PlaceRecognitionOptions.view_columns must be >= 1, got 0");
  rejects([](auto& p) { p.view_rows = -2; }, "PlaceRecognitionOptions.view_rows must be >= 1, got -2");
  rejects([](auto& p) { p.view_voxel = INFINITY; }, "PlaceRecognitionOptions.view_voxel must be > 0, got inf");
  CHECK(real::sim::placeRecognitionRuleFromString("always") == PlaceRecognitionRule::Always);
  CHECK(real::sim::placeRecognitionRuleFromString(real::sim::toString(PlaceRecognitionRule::Model)) ==
        PlaceRecognitionRule::Model);
  REQUIRE_THROWS_WITH(real::sim::placeRecognitionRuleFromString("never"),
                      "place recognition rule must be 'model' or 'always', got 'never'");
}
