#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <real/map/grid_map.hpp>
#include <real/planning/local_planner.hpp>

#include "synthetic_fan.hpp"

using real::Aabb;
using real::EntryIndex;
using real::EntryState;
using real::GridMap;
using real::LocalPlanner;
using real::LocalPlannerOptions;
using real::LocalPlanStatus;
using real::Occupancy;
using real::Vec3;
using real::test::kDeg;

namespace {

constexpr double kInf = 1e9;

// The hand-built scenarios use straight steps from p0 = (1.5, 0, 1.5) with heading +x, length
// 2.5 m, yaws ψ_j = -45°, 0, +45° (j = 0 right, 1 ahead, 2 left), second steps at -45°, 0, +45°
// relative to the first step's heading, 25 intervals: 0.1 m apart, sample_reach = 0.05 m, so
// every sample sphere has radius R = 0.4 + 0.05 = 0.45 m. First-step ends: (4, 0) ahead, (3.27, ±1.77) to
// the sides (2.5 cos 45° = 1.77).
constexpr double kR = 0.45;

GridMap openRoom() {
  // V reaches 1.7 m past every sample of the fan (|y| <= 1.77 + 2.5, x <= 6.5 < 9 - 0.45).
  GridMap map(Aabb{Vec3(0, -6, 0), Vec3(9, 6, 3)}, 0.3);
  map.fill(Occupancy::Free);
  return map;
}

const real::FrontierInViewQuery kInView = [] { return true; };
const real::FrontierInViewQuery kNotInView = [] { return false; };

Eigen::MatrixXd row(std::initializer_list<double> v) {
  Eigen::MatrixXd m(1, static_cast<Eigen::Index>(v.size()));
  Eigen::Index k = 0;
  for (double x : v) m(0, k++) = x;
  return m;
}

/// Euclidean distance from p to the closed cube of voxel v: written here, independent of the
/// map's own clearance queries.
double distanceToVoxel(const Vec3& p, const real::VoxelIndex& v, double res) {
  double s = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = v(a) * res, hi = lo + res;
    const double d = std::max({lo - p(a), 0.0, p(a) - hi});
    s += d * d;
  }
  return std::sqrt(s);
}

/// Every voxel that is not Free, over V and a ring of `margin` voxels outside it (which reads
/// Unknown), so that spheres reaching out of V meet the unknown voxels there.
std::vector<real::VoxelIndex> nonFreeVoxels(const GridMap& map, int margin) {
  std::vector<real::VoxelIndex> out;
  const real::VoxelIndex lo = map.minVoxel().array() - margin;
  const real::VoxelIndex hi = map.maxVoxel().array() + margin;
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z)
        if (map.occupancy(real::VoxelIndex(x, y, z)) != Occupancy::Free) out.emplace_back(x, y, z);
  return out;
}

double clearance(const Vec3& p, const std::vector<real::VoxelIndex>& blocked, double res) {
  double d = kInf;
  for (const auto& v : blocked) d = std::min(d, distanceToVoxel(p, v, res));
  return d;
}

}  // namespace

TEST_CASE("Wall ahead: only the side entries keep a clear continuation", "[planning]") {
  GridMap map = openRoom();
  // Wall: voxels with centre x = 4.95, cube x in [4.8, 5.1], across all of V.
  map.setBox(Aabb{Vec3(4.9, -6, 0), Vec3(5.0, 6, 3)}, Occupancy::Occupied);
  const double wall_face = 4.8;
  const auto fan = real::test::makeFan({});
  REQUIRE(fan.samples.sample_reach == Approx(0.05));

  // By hand: a straight step a -> b in this room is clear iff its largest x stays below
  // wall_face - R = 4.35 (the wall spans every y and z; V is 1.7 m away elsewhere).
  // First ends x = 4.0 and 3.27: all clear. Second steps from (4, 0) end at x >= 5.77: blocked.
  // From (3.27, ±1.77): heading 0 -> x 5.77, heading ±45° -> x 5.03 blocked; heading ±90°
  // stays at x 3.27: clear. So n_c = (1, 0, 1).
  const auto clearStep = [&](const real::test::Bezier& c) {
    return std::max(c.a.x(), c.b.x()) < wall_face - kR;
  };
  Eigen::MatrixXd n_c = Eigen::MatrixXd::Zero(1, 3);
  for (int j = 0; j < 3; ++j) {
    REQUIRE(clearStep(fan.first[static_cast<std::size_t>(j)]));
    for (int b = 0; b < 3; ++b) n_c(0, j) += clearStep(fan.second[static_cast<std::size_t>(3 * j + b)]);
  }
  REQUIRE(n_c == row({1, 0, 1}));

  // Two F_new cells at (3.3, 2.1, 1.5): 0.33 m from the left end, 2.2 m from (4, 0).
  const std::vector<Vec3> f_new = {Vec3(3.3, 2.1, 1.5), Vec3(3.3, 2.1, 1.8)};
  LocalPlannerOptions opt;
  opt.lambda = 2.0;
  opt.gamma = 0.5;
  const auto r = LocalPlanner(opt).plan(map, fan.samples, f_new, kInView);
  CHECK(r.Lambda == opt.lambda * n_c);
  CHECK(r.Gamma == row({1, 1, 1 + 2 * opt.gamma}));
  CHECK(r.G_L == row({2, 0, 2 * 2}));
  CHECK(r.state(0, 1) == EntryState::NoClearSecondStep);
  CHECK(r.state(0, 0) == EntryState::Clear);
  REQUIRE(r.status == LocalPlanStatus::Found);
  CHECK(*r.chosen == EntryIndex{0, 2});
}

TEST_CASE("Corridor turning left: the straight entry is the only safe one", "[planning]") {
  // Known free: corridor A x in [0.3, 5.7], |y| <= 1.2, and the left branch B x in [3.0, 6.3],
  // y in [-1.2, 6.0]; z in [0.3, 2.7]. Everything else Unknown (cube faces on the 0.3 grid).
  GridMap map(Aabb{Vec3(0, -6, 0), Vec3(9, 6, 3)}, 0.3);
  map.setBox(Aabb{Vec3(0.31, -1.19, 0.31), Vec3(5.69, 1.19, 2.69)}, Occupancy::Free);
  map.setBox(Aabb{Vec3(3.01, -1.19, 0.31), Vec3(6.29, 5.99, 2.69)}, Occupancy::Free);
  const auto fan = real::test::makeFan({});

  // By hand, with R = 0.45 (samples must keep |y| <= 0.75 in A, x <= 5.85, y >= -0.75 in B):
  //  - right first step reaches y = -1.77: blocked; left one reaches y = 0.9 at x = 2.4 < 3.0,
  //    0.3 m from the unknown above A: blocked;
  //  - straight first step (1.5, 0) -> (4, 0): clear. Its second steps: ahead ends at x = 6.5
  //    (> 5.85) blocked; right ends at y = -1.77 blocked; left (4, 0) -> (5.77, 1.77) stays in B
  //    with x <= 5.77 and y >= 0: clear. n_c = (0, 1, 0).
  // Three F_new cells around (3.6, 2.4): 0.71 m from the left end, 2.43 m from (4, 0).
  const std::vector<Vec3> f_new = {Vec3(3.6, 2.4, 1.2), Vec3(3.6, 2.4, 1.5), Vec3(3.6, 2.4, 1.8)};
  const auto r = LocalPlanner().plan(map, fan.samples, f_new, kInView);
  const double gamma = LocalPlannerOptions{}.gamma, lambda = LocalPlannerOptions{}.lambda;
  CHECK(r.Lambda == lambda * row({0, 1, 0}));
  CHECK(r.Gamma == row({1, 1, 1 + 3 * gamma}));
  CHECK(r.G_L == lambda * row({0, 1, 0}));
  CHECK(r.state(0, 0) == EntryState::FirstStepBlocked);
  CHECK(r.state(0, 2) == EntryState::FirstStepBlocked);
  REQUIRE(r.status == LocalPlanStatus::Found);
  CHECK(*r.chosen == EntryIndex{0, 1});  // safety wins over the frontier on the left
}

TEST_CASE("Frontier only on the right: the low right entry wins", "[planning]") {
  const GridMap map = openRoom();
  real::test::FanSpec spec;
  spec.pitches = {-20 * kDeg, 0.0, 20 * kDeg};
  const auto fan = real::test::makeFan(spec);
  // Every sample keeps > 0.45 m from the walls of V: z in [1.5 - 0.855, 1.5 + 0.855] ± 0.45
  // stays inside [0, 3]; x and y as in openRoom(). So every step is clear: Λ = 3 λ everywhere.
  // Five F_new cells within 0.26 m of the end of (pitch -20°, yaw -45°); the nearest other end
  // (adjacent pitch or yaw) is 2 · 2.5 · sin(10°) = 0.87 m from it, so all five vote for (0, 0).
  const Vec3 end00 = spec.p0_W + 2.5 * real::test::direction(-20 * kDeg, -45 * kDeg);
  std::vector<Vec3> f_new;
  for (const Vec3& d : {Vec3(0, 0, 0), Vec3(0.15, 0, 0), Vec3(0, -0.15, 0), Vec3(0, 0, 0.15),
                        Vec3(0.15, -0.15, 0.15)}) {
    f_new.push_back(end00 + d);
  }
  const auto r = LocalPlanner().plan(map, fan.samples, f_new, kInView);
  Eigen::MatrixXd gamma = Eigen::MatrixXd::Ones(3, 3);
  gamma(0, 0) += 5.0;  // default γ = 1
  CHECK(r.Lambda == Eigen::MatrixXd::Constant(3, 3, 3.0));
  CHECK(r.Gamma == gamma);
  CHECK(r.G_L == 3.0 * gamma);
  CHECK(r.frontier_cells.sum() == 5);
  REQUIRE(r.status == LocalPlanStatus::Found);
  CHECK(*r.chosen == EntryIndex{0, 0});
}

TEST_CASE("Ties go to the least heading change, then the least climb", "[planning]") {
  const GridMap map = openRoom();
  real::test::FanSpec spec;
  spec.pitches = {-20 * kDeg, 0.0, 20 * kDeg};
  spec.yaws = {-50 * kDeg, -20 * kDeg, 20 * kDeg, 50 * kDeg};
  const auto fan = real::test::makeFan(spec);
  const auto r = LocalPlanner().plan(map, fan.samples, {}, kInView);
  REQUIRE(r.G_L == Eigen::MatrixXd::Constant(3, 4, 3.0));  // all clear, Γ = 1
  // |Δψ| = 20° for j = 1, 2; level pitch i = 1; then the lower linear index: j = 1.
  REQUIRE(r.status == LocalPlanStatus::Found);
  CHECK(*r.chosen == EntryIndex{1, 1});
}

TEST_CASE("Entries needing a turn faster than yaw_rate_max are never chosen", "[planning]") {
  const GridMap map = openRoom();
  auto fan = real::test::makeFan({});
  fan.samples.first[0].peak_yaw_rate = 0.9;  // allowed (<= 1.0 rad/s)
  fan.samples.first[2].peak_yaw_rate = 1.2;  // too fast
  // All F_new near the left end: it would win if it were flyable.
  const std::vector<Vec3> f_new = {Vec3(3.3, 2.1, 1.5)};
  const auto r = LocalPlanner().plan(map, fan.samples, f_new, kInView);
  CHECK(r.state(0, 2) == EntryState::YawRateExceeded);
  CHECK(r.Lambda == row({3, 3, 0}));
  CHECK(r.Gamma == row({1, 1, 2}));
  REQUIRE(r.chosen);
  CHECK(*r.chosen == EntryIndex{0, 1});  // tie (3, 3) broken by |Δψ|
}

TEST_CASE("Trigger a: no new frontier and no F_map in view gives DeadEnd", "[planning]") {
  const GridMap map = openRoom();
  const auto fan = real::test::makeFan({});
  const auto r = LocalPlanner().plan(map, fan.samples, {}, kNotInView);
  CHECK(r.status == LocalPlanStatus::DeadEnd);
  CHECK(r.chosen);  // a safe step to keep flying while the global planner works
  CHECK(r.Gamma == Eigen::MatrixXd::Ones(1, 3));
  // With F_map in view the same scene is local exploration.
  CHECK(LocalPlanner().plan(map, fan.samples, {}, kInView).status ==
        LocalPlanStatus::Found);
}

TEST_CASE("Trigger b: no new frontier and max G_L = 0 gives CollisionAhead", "[planning]") {
  // A known-free pocket x in [0.3, 2.7]: every first step (reaching x >= 3.27) ends within R of
  // the unknown beyond it.
  GridMap map(Aabb{Vec3(0, -6, 0), Vec3(9, 6, 3)}, 0.3);
  map.setBox(Aabb{Vec3(0.31, -2.99, 0.31), Vec3(2.69, 2.99, 2.69)}, Occupancy::Free);
  const auto fan = real::test::makeFan({});
  int calls = 0;
  const real::FrontierInViewQuery counted = [&] { ++calls; return true; };
  const auto r = LocalPlanner().plan(map, fan.samples, {}, counted);
  CHECK(r.status == LocalPlanStatus::CollisionAhead);
  CHECK_FALSE(r.chosen);
  CHECK(r.G_L.maxCoeff() == 0.0);
  for (int j = 0; j < 3; ++j) CHECK(r.state(0, j) == EntryState::FirstStepBlocked);
  // (a) and (b) at once: CollisionAhead, the stronger statement.
  CHECK(LocalPlanner().plan(map, fan.samples, {}, kNotInView).status ==
        LocalPlanStatus::CollisionAhead);

  // With new frontier the same scene is Blocked. F_map is never queried: the answer cannot
  // change the outcome when no entry is safe or when F_new is non-empty.
  const auto rb = LocalPlanner().plan(map, fan.samples, {Vec3(2.4, 0, 1.5)}, counted);
  CHECK(rb.status == LocalPlanStatus::Blocked);
  CHECK_FALSE(rb.chosen);
  CHECK(calls == 0);
}

TEST_CASE("Unknown at the start blocks everything", "[planning]") {
  GridMap map = openRoom();
  map.set(map.voxelOf(Vec3(1.5, 0.0, 1.0)), Occupancy::Unknown);  // 0.2-0.5 m below p0
  const auto fan = real::test::makeFan({});
  const auto r = LocalPlanner().plan(map, fan.samples, {Vec3(4, 0, 1.5)}, kInView);
  CHECK(r.status == LocalPlanStatus::Blocked);
  CHECK(r.Lambda.maxCoeff() == 0.0);
}

TEST_CASE("Random maps: Lambda equals a brute-force reference and the chosen step is safe",
          "[planning]") {
  std::mt19937 rng(20211);
  std::uniform_real_distribution<double> ux(0.0, 9.0), uy(-4.5, 4.5), uz(0.0, 3.0),
      usize(0.3, 1.8), u01(0.0, 1.0);
  real::test::FanSpec spec;
  spec.curved = true;
  spec.pitches = {-15 * kDeg, 0.0, 15 * kDeg};
  spec.yaws = {-60 * kDeg, -30 * kDeg, 0.0, 30 * kDeg, 60 * kDeg};
  spec.second_yaws = {-40 * kDeg, 0.0, 40 * kDeg};
  const auto fan = real::test::makeFan(spec);
  const double R = 0.4 + fan.samples.sample_reach;
  int chosen = 0, blocked_entries = 0, clear_entries = 0;
  for (int trial = 0; trial < 20; ++trial) {
    GridMap map(Aabb{Vec3(0, -4.5, 0), Vec3(9, 4.5, 3)}, 0.3);
    map.fill(Occupancy::Free);
    for (int k = 0; k < 10; ++k) {
      const Vec3 c(ux(rng), uy(rng), uz(rng)), h(usize(rng), usize(rng), usize(rng));
      map.setBox(Aabb{c - h / 2, c + h / 2}, u01(rng) < 0.7 ? Occupancy::Occupied : Occupancy::Unknown);
    }
    map.setBox(Aabb{spec.p0_W.array() - 0.6, spec.p0_W.array() + 0.6}, Occupancy::Free);
    std::vector<Vec3> f_new;
    for (int k = 0; k < 50; ++k) f_new.emplace_back(ux(rng), uy(rng), uz(rng));

    const auto r = LocalPlanner().plan(map, fan.samples, f_new, kInView);
    LocalPlannerOptions via_map;
    via_map.use_map_sphere_queries = true;
    const auto r_map = LocalPlanner(via_map).plan(map, fan.samples, f_new, kInView);
    CHECK(r_map.G_L == r.G_L);  // both sphere queries implement map_view.hpp's definition
    // 3 voxels of ring outside V cover every sphere (R < 0.9 m) reaching out of it.
    const auto blocked = nonFreeVoxels(map, 3);
    const auto referenceClear = [&](const std::vector<Vec3>& pts) {
      for (const Vec3& p : pts) {
        if (!(clearance(p, blocked, 0.3) > R)) return false;
      }
      return true;
    };
    for (int e = 0; e < 15; ++e) {
      const int i = e / 5, j = e % 5;
      int n_c = 0;
      const bool first_clear = referenceClear(fan.samples.first[static_cast<std::size_t>(e)].points_W);
      if (first_clear) {
        for (int b = 0; b < 3; ++b) {
          n_c += referenceClear(fan.samples.second_points_W[static_cast<std::size_t>(3 * e + b)]);
        }
      }
      CHECK(r.Lambda(i, j) == n_c);
      CHECK(r.state(i, j) == (!first_clear ? EntryState::FirstStepBlocked
                              : n_c == 0   ? EntryState::NoClearSecondStep
                                           : EntryState::Clear));
      (n_c > 0 ? clear_entries : blocked_entries) += 1;
    }
    if (r.chosen) {
      ++chosen;
      // Dense check of the chosen curve at <= 1 cm arc length (arc per step <= max speed · dt):
      // every point keeps more than the vehicle radius from every non-free voxel cube.
      const auto& c = fan.first[static_cast<std::size_t>(r.chosen->pitch * 5 + r.chosen->yaw)];
      const int n = static_cast<int>(std::ceil(c.maxSpeed() / 0.01));
      double worst = kInf;
      for (int k = 0; k <= n; ++k) worst = std::min(worst, clearance(c.at(double(k) / n), blocked, 0.3));
      CHECK(worst > 0.4);
    }
  }
  // The maps are neither trivial nor hopeless (otherwise the checks above prove little).
  CHECK(chosen >= 10);
  CHECK(blocked_entries >= 50);
  CHECK(clear_entries >= 50);
}

TEST_CASE("Bad options and inputs are rejected with a message naming the field", "[planning]") {
  const auto bad = [](auto edit) {
    LocalPlannerOptions o;
    edit(o);
    return o;
  };
  REQUIRE_THROWS_WITH(LocalPlanner(bad([](auto& o) { o.gamma = -1; })),
                      "LocalPlannerOptions.gamma must be >= 0, got -1");
  REQUIRE_THROWS_WITH(LocalPlanner(bad([](auto& o) { o.lambda = 0; })),
                      "LocalPlannerOptions.lambda must be > 0, got 0");
  REQUIRE_THROWS_WITH(LocalPlanner(bad([](auto& o) { o.vehicle_radius = std::nan(""); })),
                      "LocalPlannerOptions.vehicle_radius must be > 0, got nan");
  REQUIRE_THROWS_WITH(LocalPlanner(bad([](auto& o) { o.yaw_rate_max = -0.5; })),
                      "LocalPlannerOptions.yaw_rate_max must be > 0, got -0.5");

  const GridMap map = openRoom();
  const LocalPlanner planner;
  auto fan = real::test::makeFan({});
  REQUIRE_THROWS_WITH(planner.plan(map, fan.samples, {Vec3(1, std::nan(""), 0)}, kInView),
                      Catch::Contains("F_new cell 0 must be finite"));
  REQUIRE_THROWS_WITH(planner.plan(map, fan.samples, {}, real::FrontierInViewQuery{}),
                      Catch::Contains("f_map_in_view"));
  auto wrong_gap = fan.samples;
  wrong_gap.sample_reach = 0.04;  // the samples are 0.1 m apart
  REQUIRE_THROWS_WITH(planner.plan(map, wrong_gap, {}, kInView),
                      Catch::Contains("more than twice PeacockSamples.sample_reach"));
  auto missing = fan.samples;
  missing.second_points_W.pop_back();
  REQUIRE_THROWS_WITH(planner.plan(map, missing, {}, kInView),
                      Catch::Contains("PeacockSamples.second_points_W must hold 9"));
  auto nan_point = fan.samples;
  nan_point.first[1].points_W[3].x() = std::nan("");
  REQUIRE_THROWS_WITH(planner.plan(map, nan_point, {}, kInView),
                      Catch::Contains("PeacockSamples.first[1].points_W sample 3 must be finite"));
}
