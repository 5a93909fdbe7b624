// The local planner on the real placed Peacock bank (PeacockBank::place / placeFrom).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <real/map/frontier.hpp>
#include <real/map/grid_map.hpp>
#include <real/planning/local_planner.hpp>
#include <real/trajectory/peacock_bank.hpp>

using real::Aabb;
using real::EntryIndex;
using real::GridMap;
using real::LocalPlanner;
using real::LocalPlannerOptions;
using real::LocalPlanStatus;
using real::Occupancy;
using real::Vec3;

namespace {

const real::FrontierInViewQuery kInView = [] { return true; };

/// Euclidean distance from p to the closed cube of voxel v (independent of MapView's queries).
double distanceToVoxel(const Vec3& p, const real::VoxelIndex& v, double res) {
  const Vec3 lo = v.cast<double>() * res;
  const Vec3 d = (lo - p).cwiseMax(p - (lo.array() + res).matrix()).cwiseMax(Vec3::Zero());
  return d.norm();
}

/// Distance from p to the nearest non-Free voxel among `blocked`.
double clearance(const Vec3& p, const std::vector<real::VoxelIndex>& blocked, double res) {
  double d = 1e9;
  for (const auto& v : blocked) d = std::min(d, distanceToVoxel(p, v, res));
  return d;
}

/// Every non-Free voxel over V and `margin` voxels around it (Unknown outside V).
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

GridMap openRoom() {
  // Both steps from p0 = (2, 0, 1.5), pitch |θ| <= 0.3 rad kept by the second step: z within
  // 1.5 ± 5 sin 0.3 = 1.5 ± 1.48, y within ±(2.5 sin 0.3 + 2.5 sin 0.6) = ±2.15, x <= 7; with
  // R < 0.5 every ball stays > 0.5 m inside V.
  GridMap map(Aabb{Vec3(0, -7, -1.5), Vec3(9, 7, 4.5)}, 0.3);
  map.fill(Occupancy::Free);
  return map;
}

}  // namespace

TEST_CASE("Bank adapter: sample reach covers the curve and yaw rates match the trajectory",
          "[planning]") {
  const real::PeacockBank bank;
  real::FlatState hover;
  hover.p_W = Vec3(1, 2, 1.5);
  hover.yaw = 0.4;
  hover.yaw_rate = 0.3;  // a profiled yaw (not following the velocity from hover)
  for (const real::PlacedPeacockBank& placed : {bank.place(Vec3(1, 2, 1.5), 0.4), bank.placeFrom(hover)}) {
    const real::PeacockSamples s = real::samplesFromBank(placed);
    REQUIRE_NOTHROW(s.validate());
    CHECK(s.sample_reach >= 0.5 * placed.maxGap());
    CHECK(s.sample_reach <= 0.5 * placed.maxGap() + 0.01);  // the bulge term is millimetres
    // Reference: the polynomial at 400 instants per step; each point must be within
    // sample_reach of some sample (that is the definition the proof needs).
    const auto within = [&](const real::PolynomialSegment<3>& seg, const std::vector<Vec3>& pts) {
      double worst = 0.0;
      for (int m = 0; m <= 400; ++m) {
        const Vec3 p = seg.evaluate(seg.duration() * m / 400.0);
        double d = 1e9;
        for (const Vec3& q : pts) d = std::min(d, (p - q).norm());
        worst = std::max(worst, d);
      }
      return worst;
    };
    for (int i = 0; i < placed.pitchCount(); ++i) {
      for (int j = 0; j < placed.yawCount(); ++j) {
        const std::size_t e = static_cast<std::size_t>(i * placed.yawCount() + j);
        CHECK(within(placed.firstStep_W(i, j), s.first[e].points_W) <= s.sample_reach);
        for (int b = 0; b < placed.secondYawCount(); ++b) {
          const auto second_W = bank.secondStep_B(i, j, b).transformed(placed.R_WB(), placed.origin_W());
          CHECK(within(second_W, s.second_points_W[e * 5 + static_cast<std::size_t>(b)]) <= s.sample_reach);
        }
        // Yaw: the dense reference from the trajectory the Explorer will fly. Sampling at
        // 2n + 1 instants can only underestimate the peak; by < 1 % for this smooth profile.
        // The reference's own 1001 instants can miss the peak too, by ~|d3 yaw / dt3| (dt / 2)^2 / 2
        // (2.8e-6 rad/s seen on the speed-stretched steps): 1e-5 allowed above it.
        const real::Trajectory traj = placed.firstStepTrajectory(i, j, 0.0);
        double peak = 0.0;
        for (int m = 0; m <= 1000; ++m) {
          peak = std::max(peak, std::abs(traj.sample(traj.duration() * m / 1000.0).yaw_rate));
        }
        CHECK(s.first[e].peak_yaw_rate <= peak + 1e-5);
        CHECK(s.first[e].peak_yaw_rate >= 0.99 * peak - 1e-9);
        CHECK(s.first[e].yaw_change ==
              Approx(real::wrapAngle(placed.endHeading(i, j) - placed.heading())).margin(1e-12));
      }
    }
  }
}

TEST_CASE("Real bank, wall 3.5 m ahead: every first step clear, no second step, CollisionAhead",
          "[planning]") {
  GridMap map = openRoom();
  // Voxels with centre x = 5.55: cube x in [5.4, 5.7], over all of V: 3.4 m ahead of p0.
  map.setBox(Aabb{Vec3(5.5, -7, -1.5), Vec3(5.6, 7, 4.5)}, Occupancy::Occupied);
  const real::PeacockBank bank;
  const auto placed = bank.place(Vec3(2, 0, 1.5), 0.0);
  // By hand: first steps end 2.5 m away at |pitch|, |yaw| <= 0.3 rad and move forward
  // throughout (v_x > 0), so x <= 4.5, 0.9 m before the wall: more than R = 0.4 + ~0.05.
  // Second steps end at x >= 2 + 2.5 cos 0.3 cos 0.3 + 2.5 cos 0.6 cos 0.3 = 6.25 > 5.4: all
  // blocked. Hence Λ = 0 and, with no new frontier, trigger (b).
  const auto r = LocalPlanner().plan(map, placed, {}, kInView);
  CHECK(r.Lambda == Eigen::MatrixXd::Zero(5, 7));
  for (const auto s : r.states) CHECK(s == real::EntryState::NoClearSecondStep);
  CHECK(r.status == LocalPlanStatus::CollisionAhead);
  CHECK_FALSE(r.chosen);
}

TEST_CASE("Real bank, frontier far to the right: the level rightmost entry wins", "[planning]") {
  const GridMap map = openRoom();
  const real::PeacockBank bank;
  const Vec3 p0(2, 0, 1.5);
  const auto placed = bank.place(p0, 0.0);
  // All clear in the open room: Λ = 5 λ. Twenty F_new cells 4 m away along yaw -0.6 rad, level:
  // the nearest end on the 2.5 m sphere of ends is the one whose direction d(θ_i, ψ_j) has the
  // largest cosine with d(0, -0.6), cos θ_i cos(ψ_j + 0.6): θ = 0 (i = 2), ψ = -0.3 (j = 0).
  std::vector<Vec3> f_new;
  for (int k = 0; k < 20; ++k) f_new.push_back(p0 + (4.0 + 0.01 * k) * real::PeacockBank::direction(0.0, -0.6));
  const auto r = LocalPlanner().plan(map, placed, f_new, kInView);
  Eigen::MatrixXd gamma = Eigen::MatrixXd::Ones(5, 7);
  gamma(2, 0) += 20.0;  // γ = 1
  CHECK(r.Lambda == Eigen::MatrixXd::Constant(5, 7, 5.0));
  CHECK(r.Gamma == gamma);
  REQUIRE(r.status == LocalPlanStatus::Found);
  CHECK(*r.chosen == EntryIndex{2, 0});
  // With no frontier, ties go to the least heading change and climb: straight and level.
  CHECK(*LocalPlanner().plan(map, placed, {}, kInView).chosen == EntryIndex{2, 3});
}

TEST_CASE("Real bank with F_map only behind the camera: trigger (a) DeadEnd from a built map",
          "[planning]") {
  // V spans x in [-3, 13]; everything with x >= 0 is known free, x < 0 is unknown. F_map is
  // then the plane of free cells at x in [0, 0.3] (their -x neighbours are unknown inside V).
  GridMap map(Aabb{Vec3(-3, -4, -1.5), Vec3(13, 4, 4.5)}, 0.3);
  map.setBox(Aabb{Vec3(0.01, -3.99, -1.49), Vec3(12.99, 3.99, 4.49)}, Occupancy::Free);
  const real::Frontier frontier(map);
  REQUIRE(frontier.size() > 100);
  for (const auto& v : frontier.cells()) REQUIRE(map.centerOf(v).x() < 0.3);

  const auto camera = real::PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 160, 120, 8.0);
  const real::PeacockBank bank;
  const auto plan = [&](const Vec3& p0, double yaw) {
    const Eigen::Isometry3d T_WC = real::cameraPoseFromBody(p0, yaw);
    const real::FrontierInViewQuery in_view = [&] {
      return frontier.inFrustum(camera, T_WC, camera.max_range, false).any;
    };
    return LocalPlanner().plan(map, bank.place(p0, yaw), {}, in_view);
  };

  // Facing +x at x = 6.5: the frontier is 6.2 m behind the camera; both steps stay in the
  // known free half (x <= 11.5 + R < 13, |y| <= 2.15, z in 1.5 ± 1.48). Nothing new, nothing
  // of F_map in view: a dead end (or revisiting), so global planning, with a safe step chosen.
  const auto dead_end = plan(Vec3(6.5, 0, 1.5), 0.0);
  CHECK(dead_end.status == LocalPlanStatus::DeadEnd);
  CHECK(dead_end.Lambda == Eigen::MatrixXd::Constant(5, 7, 5.0));  // all clear
  CHECK(dead_end.chosen);

  // Turned round at the same point the frontier plane is 6.35 m ahead, inside the 8 m range:
  // the same empty F_new is local exploration towards it.
  const auto facing = plan(Vec3(6.5, 0, 1.5), M_PI);
  CHECK(facing.status == LocalPlanStatus::Found);
  // Out of range (the frontier plane 10.35 m ahead from x = 10.5, range 8 m) it is a dead end again.
  const auto far = plan(Vec3(10.5, 0, 1.5), M_PI);
  CHECK(far.status == LocalPlanStatus::DeadEnd);
}

TEST_CASE("Real bank on random maps: same as the copied samples, and the chosen step is safe",
          "[planning]") {
  const real::PeacockBank bank;
  std::mt19937 rng(515);
  std::uniform_real_distribution<double> ux(0.0, 9.0), uy(-4.5, 4.5), uz(-0.5, 4.5),
      usize(0.3, 1.5), u01(0.0, 1.0), uyaw(-3.1, 3.1);
  int chosen = 0, clear_entries = 0, blocked_entries = 0;
  for (int trial = 0; trial < 12; ++trial) {
    // Tall enough for the ±1.48 m climb of the steepest pitch from p0.
    GridMap map(Aabb{Vec3(0, -4.5, -0.5), Vec3(9, 4.5, 4.5)}, 0.3);
    map.fill(Occupancy::Free);
    for (int k = 0; k < 10; ++k) {
      const Vec3 c(ux(rng), uy(rng), uz(rng)), h(usize(rng), usize(rng), usize(rng));
      map.setBox(Aabb{c - h / 2, c + h / 2}, u01(rng) < 0.7 ? Occupancy::Occupied : Occupancy::Unknown);
    }
    const Vec3 p0(4.5, 0.0, 2.0);
    map.setBox(Aabb{p0.array() - 0.6, p0.array() + 0.6}, Occupancy::Free);
    real::FlatState start;
    start.p_W = p0;
    start.yaw = uyaw(rng);
    start.v_W = (trial % 2 ? 1.5 : 0.5) * Vec3(std::cos(start.yaw), std::sin(start.yaw), 0.0);
    const auto placed = trial % 3 ? bank.placeFrom(start) : bank.place(p0, start.yaw);
    std::vector<Vec3> f_new;
    for (int k = 0; k < 40; ++k) f_new.emplace_back(ux(rng), uy(rng), uz(rng));

    const auto r = LocalPlanner().plan(map, placed, f_new, kInView);
    const auto r_copy = LocalPlanner().plan(map, real::samplesFromBank(placed), f_new, kInView);
    CHECK(r.G_L == r_copy.G_L);
    CHECK(r.states == r_copy.states);
    CHECK(r.chosen.has_value() == r_copy.chosen.has_value());
    clear_entries += static_cast<int>((r.Lambda.array() > 0).count());
    blocked_entries += static_cast<int>((r.Lambda.array() == 0).count());
    if (!r.chosen) continue;
    ++chosen;
    // Independent check of the chosen first step: the polynomial sampled at <= 1 cm (speed
    // <= 2 v_max over T, so T / n with n = 2 v_max T / 0.01) keeps more than the vehicle
    // radius from every non-free voxel cube, unknown ones and those outside V included.
    const auto& seg = placed.firstStep_W(r.chosen->pitch, r.chosen->yaw);
    const auto blocked = nonFreeVoxels(map, 3);
    const int n = static_cast<int>(std::ceil(2.0 * 1.5 * seg.duration() / 0.01));
    double worst = 1e9, top_speed = 0.0;
    for (int m = 0; m <= n; ++m) {
      const double t = seg.duration() * m / n;
      worst = std::min(worst, clearance(seg.evaluate(t), blocked, 0.3));
      top_speed = std::max(top_speed, seg.evaluate(t, 1).norm());
    }
    REQUIRE(top_speed <= 2.0 * 1.5);  // so the sampling above is indeed <= 1 cm
    CHECK(worst > 0.4);
  }
  INFO("chosen " << chosen << " clear " << clear_entries << " blocked " << blocked_entries);
  CHECK(chosen >= 6);
  CHECK(clear_entries >= 50);
  CHECK(blocked_entries >= 50);
}
