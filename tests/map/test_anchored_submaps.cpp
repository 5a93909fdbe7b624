// Map re-anchoring (AnchoredSubmaps): frames filed under anchors, re-fused when anchors move.
#include <cmath>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include <real/map/detail/anchored_submaps.hpp>
#include <real/map/occupancy_map.hpp>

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
