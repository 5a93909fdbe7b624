// Map re-anchoring (AnchoredSubmaps): frames filed under anchors, re-fused when anchors move.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <octomap/OcTree.h>

#include <real/map/detail/anchored_submaps.hpp>
#include <real/map/occupancy_map.hpp>

#include "box_scene.hpp"
#include "voxel_sets.hpp"

using namespace real;
using real::detail::AnchoredSubmaps;
using real_test::labelledVoxels;

namespace {

OccupancyMapOptions hallOptions() {
  OccupancyMapOptions o;
  o.bounds = Aabb{Vec3(0.0, 0.0, 0.0), Vec3(12.0, 9.0, 3.0)};
  return o;
}

/// A wall at x = wall_x (y in [2, 7], z in [0.5, 2.5]), sampled every 5 cm: the returns of a
/// sensor standing in front of it. The samples are offset from the 0.3 m voxel faces (y, z
/// start at 2.013 and 0.517), so no return lies on a face where rounding could pick either side.
std::vector<Vec3> wall(double wall_x) {
  std::vector<Vec3> points;
  for (double y = 2.013; y <= 7.0; y += 0.05) {
    for (double z = 0.517; z <= 2.5; z += 0.05) points.emplace_back(wall_x, y, z);
  }
  return points;
}

std::vector<Vec3> moved(const std::vector<Vec3>& points, const Eigen::Isometry3d& D) {
  std::vector<Vec3> out;
  for (const Vec3& p : points) out.push_back(D * p);
  return out;
}

Eigen::Isometry3d pose(const Vec3& p, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

/// Is some voxel within `reach` voxels (per axis) of v labelled `label` in `map`?
bool near(const OccupancyMap& map, const VoxelIndex& v, Occupancy label, int reach) {
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx)
        if (map.occupancy(v + VoxelIndex(dx, dy, dz)) == label) return true;
  return false;
}

/// Bit-for-bit equality of two log-odds (NaN equals NaN).
bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

/// How many voxels of `map` differ from `values` (bitwise, NaN = Unknown); also checks the
/// dense mirror and the known count against the values.
std::size_t differences(const OccupancyMap& map, const std::vector<float>& values) {
  std::size_t differ = 0, known = 0;
  const float occupied = static_cast<float>(std::log(map.options().occupancy_threshold /
                                                     (1.0 - map.options().occupancy_threshold)));
  for (std::uint32_t i = 0; i < values.size(); ++i) {
    const VoxelIndex v = map.grid().voxel(i);
    const Occupancy label = std::isnan(values[i]) ? Occupancy::Unknown
                            : values[i] >= occupied ? Occupancy::Occupied
                                                    : Occupancy::Free;
    known += !std::isnan(values[i]);
    differ += !sameBits(map.logOdds(v), values[i]) || map.occupancy(v) != label ||
              map.denseStates()[i] != static_cast<std::uint8_t>(label);
  }
  return differ + (known != map.knownCount() ? 1 : 0);
}

/// A room flown round twice, a frame per step and an anchor every three frames, each frame
/// recorded under its anchor (as the Explorer does).
struct RoomFlight {
  PinholeCamera camera = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 80, 60, 6.0);
  std::vector<Aabb> boxes = test::roomScene(3, 10);
  OccupancyMap map;
  AnchoredSubmaps submaps;
  std::vector<Eigen::Isometry3d> anchors;  ///< as recorded
  int frames = 0;

  RoomFlight() : map(roomOptions()), submaps(map) {}
  static OccupancyMapOptions roomOptions() {
    OccupancyMapOptions o;
    o.bounds = Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)};
    return o;
  }
  /// Flies `n` more frames; `now` (the anchors' current poses) places each new anchor where
  /// the estimator would put it now, and the frame is seen from there.
  void fly(int n, std::vector<Eigen::Isometry3d>& now) {
    for (int k = 0; k < n; ++k, ++frames) {
      const Eigen::Isometry3d T_WC = test::roomLoopPose(frames, 40);
      const std::size_t anchor = static_cast<std::size_t>(frames / 3);
      if (anchor == anchors.size()) {
        anchors.push_back(pose(T_WC.translation(), 0.0));
        now.push_back(anchors.back());
      }
      submaps.record(map.insertDepthImage(test::renderBoxes(boxes, camera, T_WC), camera, T_WC), anchor,
                     now[anchor]);
    }
  }
};

}  // namespace

TEST_CASE("With no anchor moved, re-fusing the submaps gives back the incremental map", "[map][reanchor]") {
  OccupancyMap map(hallOptions());
  AnchoredSubmaps submaps(map);
  const Eigen::Isometry3d A0 = pose(Vec3(1.0, 4.5, 1.5), 0.0), A1 = pose(Vec3(2.0, 4.5, 1.5), 0.2);
  // Two frames under anchor 0, one under anchor 1 and one fixed in W: every voxel gets one to
  // four updates, all far from the clamping bounds (4 misses reach -1.62 > clamp_min -2.0),
  // so the per-submap sums equal the incremental values exactly.
  submaps.record(map.insertPointCloud(wall(6.07), Vec3(1.0, 4.5, 1.5)), 0, A0);
  submaps.record(map.insertPointCloud(wall(6.07), Vec3(1.2, 4.0, 1.4)), 0, A0);
  submaps.record(map.insertPointCloud(wall(6.07), Vec3(2.0, 5.0, 1.6)), 1, A1);
  submaps.record(map.insertPointCloud(wall(6.07), Vec3(1.5, 4.5, 1.0)), std::nullopt, Eigen::Isometry3d::Identity());
  CHECK(submaps.submaps() == 3);
  const auto same = [&](std::size_t k) { return k == 0 ? A0 : A1; };
  CHECK(submaps.maxShift(same) == 0.0);
  const std::vector<float> fused = submaps.fuse(same);
  std::size_t known = 0, mismatches = 0;
  for (std::size_t i = 0; i < fused.size(); ++i) {
    const float ours = map.logOdds(map.grid().voxel(i));
    if (std::isnan(ours) != std::isnan(fused[i])) ++mismatches;
    else if (!std::isnan(ours) && std::abs(ours - fused[i]) > 1e-5f) ++mismatches;
    known += !std::isnan(ours);
  }
  CHECK(known > 800);  // not vacuous
  CHECK(mismatches == 0);
  // Replacing the map by it changes no label.
  CHECK(map.replaceLogOdds(fused).changed.empty());
}

TEST_CASE("A translated anchor carries its frames: the wall lands where the corrected pose puts it",
          "[map][reanchor]") {
  // The frame was integrated with the anchor at A_then; the estimator later finds the anchor
  // was really 0.6 m (two voxels) further in +x. Re-fused, the map must equal the map of the
  // same frame integrated at the corrected pose: a whole-voxel translation is exact.
  const Vec3 o_then(1.07, 4.53, 1.46);
  const Eigen::Isometry3d A_then = pose(o_then, 0.0);
  const Eigen::Isometry3d A_now = pose(o_then + Vec3(0.6, 0.0, 0.0), 0.0);
  const Eigen::Isometry3d D = A_now * A_then.inverse();

  OccupancyMap map(hallOptions());
  AnchoredSubmaps submaps(map);
  submaps.record(map.insertPointCloud(wall(6.07), o_then), 0, A_then);
  const auto now = [&](std::size_t) { return A_now; };
  CHECK(submaps.maxShift(now) == Approx(0.6).margin(1e-9));
  const InsertResult replaced = map.replaceLogOdds(submaps.fuse(now));
  CHECK(!replaced.changed.empty());
  CHECK(submaps.maxShift(now) < 1e-12);  // applied: nothing left to move

  OccupancyMap reference(hallOptions());
  reference.insertPointCloud(moved(wall(6.07), D), D * o_then);
  std::size_t differing = 0, known = 0;
  for (std::size_t i = 0; i < map.grid().size(); ++i) {
    const VoxelIndex v = map.grid().voxel(i);
    differing += map.occupancy(v) != reference.occupancy(v);
    known += reference.occupancy(v) != Occupancy::Unknown;
  }
  CHECK(known > 600);
  CHECK(differing == 0);
  CHECK(map.occupancyAt(Vec3(6.67, 4.5, 1.5)) == Occupancy::Occupied);  // the wall, moved
  CHECK(map.occupancyAt(Vec3(6.07, 4.5, 1.5)) == Occupancy::Free);      // where it was
  CHECK(map.knownCount() == reference.knownCount());
}

TEST_CASE("A near-translation by whole voxels re-fuses every value onto its voxel shifted by that many",
          "[map][reanchor]") {
  // Nearest-neighbour resampling under a motion that moves every voxel centre to within half a
  // voxel of the centre k voxels away is a copy shifted by k: each fused value must be the
  // unmoved fusion's value of the voxel k back, bit for bit, and nothing else may be known.
  const Vec3 o(1.07, 4.53, 1.46);
  const Eigen::Isometry3d A_then = pose(o, 0.0);
  OccupancyMap map(hallOptions());
  AnchoredSubmaps submaps(map);
  submaps.record(map.insertPointCloud(wall(6.07), o), 0, A_then);
  submaps.record(map.insertPointCloud(wall(5.83), o + Vec3(0.4, 0.2, 0.0)), 0, A_then);
  const std::vector<float> unmoved = submaps.fuse([&](std::size_t) { return A_then; });
  struct Case {
    VoxelIndex k;
    Vec3 off;     ///< [m] translation beyond k voxels, under half a voxel
    double yaw;   ///< [rad] about the anchor, small enough to move no corner by half a voxel
  };
  const double res = map.resolution();
  for (const Case& c : {Case{VoxelIndex(0, 0, 0), Vec3(0.08, -0.06, 0.05), 0.004},
                        Case{VoxelIndex(2, 0, 0), Vec3(-0.1, 0.02, 0.0), -0.003},
                        Case{VoxelIndex(-1, 3, 1), Vec3(0.05, 0.1, -0.09), 0.0},
                        Case{VoxelIndex(1, -2, 0), Vec3(0.0, 0.0, 0.0), 0.005}}) {
    const Eigen::Isometry3d D = Eigen::Translation3d(c.k.cast<double>() * res + c.off) * Eigen::Translation3d(o) *
                                Eigen::AngleAxisd(c.yaw, Vec3::UnitZ()) * Eigen::Translation3d(-o);
    const Eigen::Isometry3d A_now = D * A_then;
    const std::vector<float> fused = submaps.fuse([&](std::size_t) { return A_now; });
    submaps.fuse([&](std::size_t) { return A_then; });  // back, for the next case
    std::size_t known = 0, mismatches = 0;
    for (std::size_t i = 0; i < fused.size(); ++i) {
      const VoxelIndex back = map.grid().voxel(i) - c.k;
      const float expected = map.grid().contains(back) ? unmoved[map.grid().linear(back)]
                                                       : std::numeric_limits<float>::quiet_NaN();
      if (std::isnan(expected) != std::isnan(fused[i]) || (!std::isnan(expected) && expected != fused[i])) ++mismatches;
      known += !std::isnan(fused[i]);
    }
    INFO("k " << c.k.transpose() << ", offset " << c.off.transpose() << ", yaw " << c.yaw);
    CHECK(known > 800);
    CHECK(mismatches == 0);
  }
}

TEST_CASE("An anchor moved far outside V takes its frames out of the map", "[map][reanchor]") {
  // 1e12 m: a voxel index there does not fit an int, and converting one was undefined
  // behaviour (fuzz/regressions/explorer/far_reanchor). The frame's voxels leave V; a frame
  // fixed in W stays.
  OccupancyMap map(hallOptions());
  AnchoredSubmaps submaps(map);
  const Eigen::Isometry3d A_then = pose(Vec3(1.07, 4.53, 1.46), 0.0);
  submaps.record(map.insertPointCloud(wall(6.07), Vec3(1.07, 4.53, 1.46)), 0, A_then);
  OccupancyMap fixed(hallOptions());
  const InsertResult kept = fixed.insertPointCloud(wall(3.07), Vec3(1.5, 4.5, 1.0));
  submaps.record(map.insertPointCloud(wall(3.07), Vec3(1.5, 4.5, 1.0)), std::nullopt, Eigen::Isometry3d::Identity());
  REQUIRE(!kept.changed.empty());
  for (const double far : {1e12, -1e12}) {
    const auto gone = [&](std::size_t) { return pose(Vec3(far, 4.53, 1.46), 0.0); };
    map.replaceLogOdds(submaps.fuse(gone));
    CHECK(map.denseStates() == fixed.denseStates());
  }
}

TEST_CASE("A rotated anchor keeps every wall voxel and leaves no hole in the free space it carries",
          "[map][reanchor]") {
  // A yaw correction of 0.1 rad about the anchor: nearest-neighbour resampling cannot equal the
  // reference exactly, but every occupied voxel of the reference must have an occupied fused
  // voxel within one voxel and vice versa, and no voxel that the reference sees free, away
  // from the carried footprint's edge, may be left Unknown (a hole would be a false frontier).
  const Vec3 o(2.07, 4.53, 1.46);
  const Eigen::Isometry3d A_then = pose(o, 0.0), A_now = pose(o, 0.1);
  const Eigen::Isometry3d D = A_now * A_then.inverse();
  OccupancyMap map(hallOptions());
  AnchoredSubmaps submaps(map);
  submaps.record(map.insertPointCloud(wall(6.07), o), 3, A_then);
  const auto now = [&](std::size_t) { return A_now; };
  CHECK(submaps.maxShift(now) > 0.4);  // the wall's far corners move by ~0.5 m
  map.replaceLogOdds(submaps.fuse(now));

  OccupancyMap reference(hallOptions());
  reference.insertPointCloud(moved(wall(6.07), D), o);
  const std::vector<VoxelIndex> ref_occupied = labelledVoxels(reference, Occupancy::Occupied);
  const std::vector<VoxelIndex> fused_occupied = labelledVoxels(map, Occupancy::Occupied);
  REQUIRE(ref_occupied.size() > 100);
  int missing = 0, extra = 0, holes = 0, interior = 0;
  for (const VoxelIndex& v : ref_occupied) missing += !near(map, v, Occupancy::Occupied, 1);
  for (const VoxelIndex& v : fused_occupied) extra += !near(reference, v, Occupancy::Occupied, 1);
  for (const VoxelIndex& v : labelledVoxels(reference, Occupancy::Free)) {
    // Interior: the reference's whole 3 x 3 x 3 block around v is free.
    bool inside = true;
    for (int dz = -1; dz <= 1 && inside; ++dz)
      for (int dy = -1; dy <= 1 && inside; ++dy)
        for (int dx = -1; dx <= 1 && inside; ++dx)
          inside = reference.occupancy(v + VoxelIndex(dx, dy, dz)) == Occupancy::Free;
    if (!inside) continue;
    ++interior;
    holes += map.occupancy(v) == Occupancy::Unknown;
  }
  CHECK(missing == 0);
  CHECK(extra == 0);
  CHECK(interior > 100);
  CHECK(holes == 0);
}

TEST_CASE("Re-anchoring rejects bad input by name and leaves the map as it was", "[map][reanchor]") {
  OccupancyMap map(hallOptions());
  AnchoredSubmaps submaps(map);
  InsertResult frame = map.insertPointCloud(wall(6.07), Vec3(1.0, 4.5, 1.5));
  InsertResult stripped = frame;
  stripped.touched_hit.pop_back();
  REQUIRE_THROWS_WITH(submaps.record(stripped, 0, Eigen::Isometry3d::Identity()),
                      Catch::Contains("AnchoredSubmaps::record needs one hit flag per touched voxel"));
  CHECK(submaps.submaps() == 0);

  const std::size_t known = map.knownCount();
  const float probe = map.logOdds(map.voxelOf(Vec3(6.0, 4.5, 1.5)));
  REQUIRE_THROWS_WITH(map.replaceLogOdds(std::vector<float>(3, 0.0f)),
                      Catch::Contains("OccupancyMap::replaceLogOdds needs"));
  std::vector<float> bad(map.grid().size(), std::numeric_limits<float>::quiet_NaN());
  bad[7] = std::numeric_limits<float>::infinity();
  REQUIRE_THROWS_WITH(map.replaceLogOdds(bad), Catch::Contains("infinite log-odds"));
  CHECK(map.knownCount() == known);
  CHECK(map.logOdds(map.voxelOf(Vec3(6.0, 4.5, 1.5))) == probe);

  MapReanchorOptions o;
  o.min_shift = -0.1;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("MapReanchorOptions.min_shift"));
}

TEST_CASE("An incremental re-fuse gives the map a whole re-fuse gives, bit for bit", "[map][reanchor]") {
  // Corrections of every size (most anchors a few centimetres, some by voxels, some rotated),
  // with frames flown between them: after each refuse() the map must hold exactly what fusing
  // every submap from scratch where it is placed gives, and no submap may lag its anchor by
  // min_shift or more.
  const double min_shift = 0.1;
  RoomFlight f;
  std::vector<Eigen::Isometry3d> now;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  f.fly(30, now);
  std::size_t moved_total = 0, partial = 0, rewritten = 0;
  for (int round = 0; round < 8; ++round) {
    for (std::size_t k = 0; k < now.size(); ++k) {
      const double r = 0.5 * (u(rng) + 1.0);
      const double size = r < 0.6 ? 0.03 : r < 0.9 ? 0.15 : 0.5;  // [m], and size / 5 rad
      Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
      D.linear() = Eigen::AngleAxisd(0.2 * size * u(rng), Vec3::UnitZ()).toRotationMatrix();
      D.translation() = size * Vec3(u(rng), u(rng), 0.3 * u(rng));
      now[k] = D * now[k];
    }
    const auto at = [&](std::size_t k) { return now[k]; };
    const AnchoredSubmaps::Refused r = f.submaps.refuse(at, min_shift);
    if (r.full) {
      REQUIRE(r.values.size() == f.map.grid().size());
      f.map.replaceLogOdds(r.values);
    } else {
      ++partial;
      rewritten += r.voxels.size();
      CHECK(std::is_sorted(r.voxels.begin(), r.voxels.end()));
      f.map.replaceLogOdds(r.voxels, r.values);
    }
    moved_total += r.moved;
    CHECK(differences(f.map, f.submaps.fuseAsPlaced()) == 0);
    CHECK(f.submaps.maxShift(at) < min_shift);
    f.fly(6, now);  // new frames, recorded where their anchors are now
  }
  CHECK(partial == 7);
  CHECK(moved_total > 0);
  CHECK(moved_total < 8 * f.submaps.submaps());  // some stayed put
  CHECK(rewritten > 0);
}

TEST_CASE("Frames recorded since the last re-fuse and moved with their anchor leave nothing behind",
          "[map][reanchor]") {
  // Only the newest anchor moves (by 0.9 m): its frames were integrated where it stood, so
  // their voxels there must be re-fused too, not only where they land.
  RoomFlight f;
  std::vector<Eigen::Isometry3d> now;
  f.fly(12, now);
  const auto at = [&](std::size_t k) { return now[k]; };
  REQUIRE(f.submaps.refuse(at, 0.1).full);
  f.map.replaceLogOdds(f.submaps.fuseAsPlaced());
  f.fly(3, now);  // a new anchor, not yet fused
  now.back() = pose(Vec3(0.0, 0.9, 0.0), 0.0) * now.back();
  const AnchoredSubmaps::Refused r = f.submaps.refuse(at, 0.1);
  REQUIRE(!r.full);
  CHECK(r.moved == 1);
  f.map.replaceLogOdds(r.voxels, r.values);
  CHECK(differences(f.map, f.submaps.fuseAsPlaced()) == 0);
}

TEST_CASE("With min_shift 0 every submap follows its anchor, as a whole re-fuse does", "[map][reanchor]") {
  RoomFlight f;
  std::vector<Eigen::Isometry3d> now;
  f.fly(24, now);
  AnchoredSubmaps twin(f.map);  // the same frames, fused whole each time
  {
    RoomFlight g;
    std::vector<Eigen::Isometry3d> g_now;
    for (int k = 0; k < 24; ++k) {
      const Eigen::Isometry3d T_WC = test::roomLoopPose(k, 40);
      const std::size_t anchor = static_cast<std::size_t>(k / 3);
      twin.record(g.map.insertDepthImage(test::renderBoxes(g.boxes, g.camera, T_WC), g.camera, T_WC), anchor,
                  f.anchors[anchor]);
    }
  }
  for (int round = 0; round < 3; ++round) {
    for (std::size_t k = 0; k < now.size(); ++k) {
      Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
      D.linear() = Eigen::AngleAxisd(0.004 * (round + 1) * double(k % 3), Vec3::UnitZ()).toRotationMatrix();
      D.translation() = Vec3(0.02 * double(k % 5), -0.01 * double(round), 0.0);
      now[k] = D * now[k];
    }
    const auto at = [&](std::size_t k) { return now[k]; };
    const AnchoredSubmaps::Refused r = f.submaps.refuse(at, 0.0);
    CHECK(r.moved == f.submaps.submaps());
    if (r.full) {
      f.map.replaceLogOdds(r.values);
    } else {
      f.map.replaceLogOdds(r.voxels, r.values);
    }
    CHECK(differences(f.map, twin.fuse(at)) == 0);
  }
}

TEST_CASE("A partial log-odds replacement keeps the octree in step and rejects bad input by name",
          "[map][reanchor]") {
  OccupancyMap map(hallOptions());
  map.insertPointCloud(wall(6.07), Vec3(1.0, 4.5, 1.5));
  const VoxelIndex wall_v = map.voxelOf(Vec3(6.07, 4.5, 1.5));
  const VoxelIndex free_v = map.voxelOf(Vec3(3.0, 4.5, 1.5));
  const VoxelIndex unknown_v = map.voxelOf(Vec3(9.0, 8.5, 2.5));
  REQUIRE(map.occupancy(wall_v) == Occupancy::Occupied);
  REQUIRE(map.occupancy(free_v) == Occupancy::Free);
  REQUIRE(map.occupancy(unknown_v) == Occupancy::Unknown);
  const auto idx = [&](const VoxelIndex& v) { return static_cast<std::uint32_t>(map.grid().linear(v)); };
  const std::size_t known = map.knownCount();
  const float nan = std::numeric_limits<float>::quiet_NaN();

  // Bad input: nothing changes.
  REQUIRE_THROWS_WITH(map.replaceLogOdds({idx(wall_v)}, {}), Catch::Contains("one value per voxel"));
  REQUIRE_THROWS_WITH(map.replaceLogOdds({static_cast<std::uint32_t>(map.grid().size())}, {0.0f}),
                      Catch::Contains("outside the grid"));
  REQUIRE_THROWS_WITH(map.replaceLogOdds({idx(free_v), idx(wall_v)}, {-1.0f, std::numeric_limits<float>::infinity()}),
                      Catch::Contains("infinite log-odds"));
  CHECK(map.knownCount() == known);
  CHECK(map.occupancy(free_v) == Occupancy::Free);

  // The wall voxel becomes Unknown, the free one Occupied, the unknown one Free.
  const InsertResult r = map.replaceLogOdds({idx(wall_v), idx(free_v), idx(unknown_v)}, {nan, 2.0f, -1.0f});
  CHECK(r.changed.size() == 3);
  CHECK(map.knownCount() == known);  // one known voxel lost, one gained
  CHECK(map.occupancy(wall_v) == Occupancy::Unknown);
  CHECK(map.occupancy(free_v) == Occupancy::Occupied);
  CHECK(map.occupancy(unknown_v) == Occupancy::Free);
  const octomap::OcTree& tree = map.octree();
  const auto node = [&](const VoxelIndex& v) {
    return tree.search(octomap::OcTreeKey(static_cast<octomap::key_type>(v.x() + 32768),
                                          static_cast<octomap::key_type>(v.y() + 32768),
                                          static_cast<octomap::key_type>(v.z() + 32768)));
  };
  CHECK(node(wall_v) == nullptr);
  REQUIRE(node(free_v) != nullptr);
  CHECK(node(free_v)->getLogOdds() == Approx(2.0f));
  REQUIRE(node(unknown_v) != nullptr);
  CHECK(node(unknown_v)->getLogOdds() == Approx(-1.0f));
}
