// InsertionMode::Downsampled (one ray per end voxel) against plain OctoMap insertPointCloud of
// the full cloud (what InsertionMode::Exact reproduces exactly).
#include <random>
#include <set>
#include <tuple>

#include <catch2/catch.hpp>
#include <octomap/OcTree.h>

#include <real/map/occupancy_map.hpp>

#include "box_scene.hpp"
#include "octomap_reference.hpp"

using namespace real;

namespace {

struct Comparison {
  std::size_t ref_known = 0, ours_known = 0;
  std::size_t missing = 0;  ///< known in the reference, unknown in ours
  std::size_t extra = 0;    ///< unknown in the reference, known in ours
  std::size_t occ_ref_free_ours = 0, free_ref_occ_ours = 0;
  std::size_t extra_isolated = 0;    ///< extra with no face neighbour known in the reference
  std::size_t missing_isolated = 0;  ///< missing with no face neighbour known in ours
  std::size_t missing_interior = 0;  ///< missing with all face neighbours known in the reference
  std::size_t ours_free_in_box = 0, ref_free_in_box = 0;  ///< free voxels with centre inside a box
};

bool insideBox(const std::vector<Aabb>& boxes, const Vec3& p, double margin) {
  for (const Aabb& b : boxes)
    if ((p.array() > b.min.array() + margin).all() && (p.array() < b.max.array() - margin).all()) return true;
  return false;
}

Comparison compare(const OccupancyMap& ours, const octomap::OcTree& ref, const std::vector<Aabb>& boxes) {
  Comparison c;
  const VoxelIndex lo = ours.minVoxel(), hi = ours.maxVoxel();
  const auto refState = [&](const VoxelIndex& v) {
    return ours.inBounds(v) ? test::plainOccupancy(ref, v) : Occupancy::Unknown;
  };
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex v(x, y, z);
        const Occupancy r = refState(v), o = ours.occupancy(v);
        c.ref_known += r != Occupancy::Unknown;
        c.ours_known += o != Occupancy::Unknown;
        c.occ_ref_free_ours += r == Occupancy::Occupied && o == Occupancy::Free;
        c.free_ref_occ_ours += r == Occupancy::Free && o == Occupancy::Occupied;
        const bool in_box = insideBox(boxes, ours.centerOf(v), 0.0);
        c.ours_free_in_box += o == Occupancy::Free && in_box;
        c.ref_free_in_box += r == Occupancy::Free && in_box;
        if ((r == Occupancy::Unknown) == (o == Occupancy::Unknown)) continue;
        bool next_to_known = false, all_ref_known = true;
        for (int k = 0; k < 6; ++k) {
          const VoxelIndex n = v + detail::faceNeighbourOffsets()[k];
          next_to_known |= (r == Occupancy::Unknown ? refState(n) : ours.occupancy(n)) != Occupancy::Unknown;
          all_ref_known &= refState(n) != Occupancy::Unknown;
        }
        if (r != Occupancy::Unknown) c.missing_interior += all_ref_known;
        if (r == Occupancy::Unknown) {
          ++c.extra;
          c.extra_isolated += !next_to_known;
        } else {
          ++c.missing;
          c.missing_isolated += !next_to_known;
        }
      }
  return c;
}

/// The bounds every Downsampled-vs-plain comparison must meet. Measured on the scenes below
/// (docs/performance.md): missing <= 4.96 % of the reference's known voxels (a thin rim: one ray
/// per end voxel leaves some voxels at the edges of a ray fan, the frustum's sides and the
/// silhouettes, untraversed), extra <= 0.06 % (the mean ray crosses a voxel no single ray
/// leaves before its end), and no disagreement at all on which voxels are occupied. The bounds
/// add about 25 % to the measured worst case so that a small, legitimate change of arithmetic
/// does not fail them, while one ray per PIXEL lost or a shifted end voxel would.
void requireBoundedDifference(const Comparison& c) {
  INFO("ref known " << c.ref_known << ", ours " << c.ours_known << ", missing " << c.missing
                    << ", extra " << c.extra << ", missing inside the known region " << c.missing_interior);
  REQUIRE(c.ref_known > 1000);  // not vacuous
  REQUIRE(double(c.missing) <= 0.06 * double(c.ref_known));
  REQUIRE(double(c.extra) <= 0.001 * double(c.ref_known));
  // Nearly all missing voxels lie on the rim of the reference's known region (some face
  // neighbour unknown there too): measured <= 0.2 % of the known voxels inside it.
  REQUIRE(double(c.missing_interior) <= 0.003 * double(c.ref_known));
  // Every difference touches the known region of the other map: no knowledge far from the
  // reference's, no hole away from our own.
  REQUIRE(c.extra_isolated == 0);
  REQUIRE(c.missing_isolated <= 2);
  // Safety: the voxels the full cloud finds occupied are exactly ours (same end voxels, and a
  // voxel's misses never outnumber the reference's enough to flip it on these scenes); in
  // particular an occupied voxel of the reference is never free in ours.
  REQUIRE(c.occ_ref_free_ours == 0);
  REQUIRE(c.free_ref_occ_ours == 0);
  // Free voxels whose centre lies inside an obstacle (the reference has them too, where a ray
  // crosses a box's corner): never more than the reference's.
  REQUIRE(c.ours_free_in_box <= c.ref_free_in_box);
}

OccupancyMapOptions roomOptions() {
  OccupancyMapOptions o;
  o.bounds = Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)};
  return o;
}

}  // namespace

TEST_CASE("Downsampled integration stays within a thin rim of plain insertPointCloud on the benchmark loop",
          "[map][occupancy][downsampled]") {
  // BM_MapInsertFrame's frames (640 x 480, 90 x 67.5 deg, r_max 6 m, room with 14 boxes), every
  // third one of the 36-frame loop, each compared after insertion.
  const OccupancyMapOptions opt = roomOptions();
  REQUIRE(opt.insertion == InsertionMode::Downsampled);  // the default
  const auto boxes = test::roomScene(1, 14);
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 640, 480, 6.0);
  OccupancyMap map(opt);
  octomap::OcTree ref = test::plainTree(opt);
  for (int i = 0; i < 36; i += 3) {
    const Eigen::Isometry3d T_WC = test::roomLoopPose(i, 36);
    const DepthImage image = test::renderBoxes(boxes, cam, T_WC);
    const InsertResult r = map.insertDepthImage(image, cam, T_WC);
    REQUIRE(r.rays < r.hits / 100);  // hundreds of pixels per end voxel
    test::plainInsert(ref, backProjectDepth(image, cam, T_WC), T_WC.translation(), 6.0);
    requireBoundedDifference(compare(map, ref, boxes));
  }
}

TEST_CASE("Downsampled integration stays within a thin rim of plain insertPointCloud in random rooms",
          "[map][occupancy][downsampled]") {
  // Random rooms and poses (pitch too), frames alternately as depth images and as point clouds.
  for (unsigned seed : {1u, 2u, 3u}) {
    const OccupancyMapOptions opt = roomOptions();
    const auto boxes = test::roomScene(seed, 10);
    const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 320, 240, 6.0);
    OccupancyMap map(opt);
    octomap::OcTree ref = test::plainTree(opt);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(1.5, 10.5), y(1.5, 8.5), z(0.8, 2.2), yaw(-3.1, 3.1), pitch(-0.3, 0.3);
    for (int i = 0; i < 8; ++i) {
      // One draw per declaration, in the order GCC evaluated the former single call (right to
      // left; clang goes left to right), so the poses are the same with every compiler.
      const double pitch_i = pitch(rng), yaw_i = yaw(rng), z_i = z(rng), y_i = y(rng), x_i = x(rng);
      const Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(x_i, y_i, z_i), yaw_i, pitch_i);
      const DepthImage image = test::renderBoxes(boxes, cam, T_WC);
      const std::vector<Vec3> cloud = backProjectDepth(image, cam, T_WC);
      if (i % 2) map.insertDepthImage(image, cam, T_WC); else map.insertPointCloud(cloud, T_WC.translation());
      test::plainInsert(ref, cloud, T_WC.translation(), 6.0);
    }
    requireBoundedDifference(compare(map, ref, boxes));
  }
}

TEST_CASE("Downsampled integration traces one ray per distinct end voxel and hits exactly the end voxels",
          "[map][occupancy][downsampled]") {
  // Brute force over the float cloud: the distinct end voxels of returns within r_max and of
  // the r_max ends of the others (OctoMap's truncation), counted separately.
  using Key = std::tuple<int, int, int>;
  const OccupancyMapOptions opt = roomOptions();
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> px(-1.0, 13.0), py(-1.0, 11.0), pz(-1.0, 4.0);
  const Vec3 o(5.13, 4.87, 1.52);
  std::vector<Vec3> cloud;
  for (int i = 0; i < 20000; ++i) {
    const double z = pz(rng), y = py(rng), x = px(rng);  // GCC's order of the former emplace_back's arguments
    cloud.emplace_back(x, y, z);
  }
  for (int i = 0; i < 5000; ++i) cloud.push_back(cloud[i]);  // repeated points share their voxel
  const float of[3] = {float(o.x()), float(o.y()), float(o.z())};
  std::set<Key> hit_keys, hit_keys_in_V, truncated_keys;
  const double f = 1.0 / opt.resolution;  // OctoMap's key: floor(coordinate * (1 / res))
  const auto keyOf = [&](const float* p) {
    return Key{int(std::floor(f * double(p[0]))), int(std::floor(f * double(p[1]))), int(std::floor(f * double(p[2])))};
  };
  OccupancyMap probe(opt);
  for (const Vec3& p : cloud) {
    const float q[3] = {float(p.x()), float(p.y()), float(p.z())};
    const float d[3] = {q[0] - of[0], q[1] - of[1], q[2] - of[2]};
    const double dist = std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    if (dist <= opt.max_range) {
      hit_keys.insert(keyOf(q));
      const Key k = keyOf(q);
      if (probe.inBounds(VoxelIndex(std::get<0>(k), std::get<1>(k), std::get<2>(k)))) hit_keys_in_V.insert(k);
    } else {
      float e[3];
      for (int a = 0; a < 3; ++a) e[a] = of[a] + (d[a] / float(dist)) * float(opt.max_range);
      truncated_keys.insert(keyOf(e));
    }
  }
  OccupancyMap map(opt);
  const InsertResult r = map.insertPointCloud(cloud, o);
  REQUIRE(truncated_keys.size() > 100);
  REQUIRE(r.rays == hit_keys.size() + truncated_keys.size());
  REQUIRE(r.occupied_updates == hit_keys_in_V.size());
  OccupancyMapOptions exact = opt;
  exact.insertion = InsertionMode::Exact;
  OccupancyMap reference(exact);
  const InsertResult e = reference.insertPointCloud(cloud, o);
  REQUIRE(e.rays == cloud.size());
  REQUIRE(e.occupied_updates == r.occupied_updates);
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex v(x, y, z);
        REQUIRE((map.occupancy(v) == Occupancy::Occupied) == (reference.occupancy(v) == Occupancy::Occupied));
      }
}
