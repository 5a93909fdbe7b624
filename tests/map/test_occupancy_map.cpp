// OccupancyMap integration (section III.B) against plain OctoMap and against geometry.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <tuple>

#include <catch2/catch.hpp>
#include <octomap/OcTree.h>

#include <real/map/grid_map.hpp>
#include <real/map/occupancy_map.hpp>

#include "box_scene.hpp"
#include "octomap_reference.hpp"

using namespace real;
using real::test::plainInsert;
using real::test::plainTree;

namespace {

using Key = std::tuple<int, int, int>;
Key keyOf(const VoxelIndex& v) { return {v.x(), v.y(), v.z()}; }

OccupancyMapOptions roomOptions(InsertionMode mode = InsertionMode::Downsampled) {
  OccupancyMapOptions o;
  o.bounds = Aabb{Vec3(0.05, 0.05, 0.05), Vec3(11.95, 9.95, 2.95)};
  o.insertion = mode;
  return o;
}

/// Every voxel of V: known in one iff known in the other, and the same float log-odds (the
/// mirror repeats OctoMap's float arithmetic, so equality is exact, no tolerance).
void requireSameAsPlain(const OccupancyMap& map, const octomap::OcTree& plain) {
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  std::size_t known = 0, mismatches = 0;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const octomap::OcTreeNode* n = plain.search(octomap::OcTreeKey(
            octomap::key_type(x + 32768), octomap::key_type(y + 32768), octomap::key_type(z + 32768)));
        const float ours = map.logOdds(VoxelIndex(x, y, z));
        if ((n != nullptr) != !std::isnan(ours)) ++mismatches;
        else if (n != nullptr && n->getLogOdds() != ours) ++mismatches;
        if (n != nullptr) ++known;
      }
  CHECK(known > 1000);  // the comparison is not vacuous
  REQUIRE(mismatches == 0);
}

Eigen::Isometry3d randomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> x(1.5, 10.5), y(1.5, 8.5), z(0.8, 2.2), yaw(-3.1, 3.1),
      pitch(-0.3, 0.3);
  return cameraPoseFromBody(Vec3(x(rng), y(rng), z(rng)), yaw(rng), pitch(rng));
}

}  // namespace

TEST_CASE("OccupancyMapOptions validate names the bad field", "[map][occupancy]") {
  const auto bad = [](auto mutate) {
    OccupancyMapOptions o = roomOptions();
    mutate(o);
    return o;
  };
  REQUIRE_NOTHROW(roomOptions().validate());
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.resolution = 0.0; }).validate(),
                      Catch::Contains("OccupancyMapOptions.resolution must be > 0, got 0"));
  REQUIRE_THROWS_WITH(OccupancyMapOptions{}.validate(), Catch::Contains("OccupancyMapOptions.bounds.max"));
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.max_range = -1.0; }).validate(),
                      Catch::Contains("OccupancyMapOptions.max_range must be > 0, got -1"));
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.prob_hit = 0.4; }).validate(),
                      Catch::Contains("OccupancyMapOptions.prob_hit must be > 0.5, got 0.4"));
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.prob_miss = 0.6; }).validate(),
                      Catch::Contains("OccupancyMapOptions.prob_miss must be < 0.5, got 0.6"));
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.clamp_max = 1.0; }).validate(),
                      Catch::Contains("OccupancyMapOptions.clamp_max must be in (0, 1), got 1"));
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.clamp_min = 0.6; }).validate(),
                      Catch::Contains("clamp_min < occupancy_threshold < clamp_max"));
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.bounds.max.x() = 1e5; }).validate(),
                      Catch::Contains("beyond OctoMap's key range"));
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.insertion = static_cast<InsertionMode>(7); }).validate(),
                      Catch::Contains("OccupancyMapOptions.insertion must be Downsampled or Exact, got 7"));
  REQUIRE_THROWS_WITH(bad([](auto& o) { o.max_points = 0; }).validate(),
                      Catch::Contains("OccupancyMapOptions.max_points"));
  OccupancyMapOptions huge = roomOptions();
  huge.max_voxels = 1000;
  REQUIRE_THROWS_WITH(OccupancyMap(huge), Catch::Contains("more than max_voxels = 1000"));
}

TEST_CASE("A depth frame of a wall marks exactly the hit voxels occupied and the traversed voxels free",
          "[map][occupancy]") {
  // Camera at a generic position (no ray meets a voxel edge exactly) 2.4 m in front of a wall at
  // x = 4.07 that fills the whole image. The reference is plain geometry, not a DDA: a voxel is
  // free iff some pixel's segment origin -> hit point passes through its cube and leaves it
  // before the hit point, and it is not a hit voxel; occupied iff a hit point lies in it.
  // Exact mode: every pixel's ray is traced (Downsampled is bounded against Exact in
  // test_insertion_modes.cpp).
  OccupancyMapOptions opt;
  opt.bounds = Aabb{Vec3(0, -3, -1), Vec3(6, 3, 3)};
  opt.insertion = InsertionMode::Exact;
  OccupancyMap map(opt);
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 48, 36, 6.0);
  const Vec3 o(1.6712, 0.1237, 1.0419);
  const double wall_x = 4.07;
  const Eigen::Isometry3d T_WC = cameraPoseFromBody(o, 0.0);
  const DepthImage image = test::renderBoxes({{Vec3(wall_x, -20, -20), Vec3(wall_x + 1, 20, 20)}}, cam, T_WC);
  const InsertResult r = map.insertDepthImage(image, cam, T_WC);
  REQUIRE(r.hits == 48u * 36u);
  REQUIRE(r.no_return == 0);

  const double res = opt.resolution;
  std::vector<Vec3> hits;
  std::set<Key> expected_occ, expected_free;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      // Optical frame -> world for yaw 0: x_W = z_C, y_W = -x_C, z_W = -y_C.
      const Vec3 ray_C = cam.ray(u, v);
      const double t = (wall_x - o.x()) / ray_C.z();
      hits.push_back(o + t * Vec3(ray_C.z(), -ray_C.x(), -ray_C.y()));
      expected_occ.insert(keyOf((hits.back() / res).array().floor().cast<int>().matrix()));
    }
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        if (expected_occ.count({x, y, z})) continue;
        const Vec3 cmin = Vec3(x, y, z) * res, cmax = cmin.array() + res;
        const bool origin_voxel = (o.array() >= cmin.array()).all() && (o.array() < cmax.array()).all();
        bool traversed = origin_voxel;
        for (std::size_t i = 0; i < hits.size() && !traversed; ++i) {
          const Vec3 d = hits[i] - o;
          double t0 = -1e300, t1 = 1e300;
          for (int a = 0; a < 3; ++a) {
            double ta = (cmin[a] - o[a]) / d[a], tb = (cmax[a] - o[a]) / d[a];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
          }
          traversed = t0 < t1 && t1 > 0.0 && t1 <= 1.0;  // passes through and exits before the hit
        }
        if (traversed) expected_free.insert({x, y, z});
      }
  std::set<Key> occ, fr;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Occupancy s = map.occupancy(VoxelIndex(x, y, z));
        if (s == Occupancy::Occupied) occ.insert({x, y, z});
        if (s == Occupancy::Free) fr.insert({x, y, z});
      }
  REQUIRE(occ == expected_occ);
  REQUIRE(fr == expected_free);
  REQUIRE(r.occupied_updates == expected_occ.size());
  REQUIRE(r.free_updates == expected_free.size());
  REQUIRE(map.knownCount() == occ.size() + fr.size());
}

TEST_CASE("Exact integration equals plain insertPointCloud voxel for voxel", "[map][occupancy]") {
  // Random rooms, random camera poses, 4 frames each: our map and a plain OcTree fed the same
  // float cloud agree on every voxel of V, in known/unknown state and in log-odds.
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto boxes = test::roomScene(seed, 8);
    const OccupancyMapOptions opt = roomOptions(InsertionMode::Exact);
    OccupancyMap map(opt);
    octomap::OcTree plain = plainTree(opt);
    const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 160, 120, 6.0);
    std::mt19937 rng(seed);
    for (int frame = 0; frame < 4; ++frame) {
      const Eigen::Isometry3d T_WC = randomPose(rng);
      const DepthImage image = test::renderBoxes(boxes, cam, T_WC);
      map.insertDepthImage(image, cam, T_WC);
      plainInsert(plain, backProjectDepth(image, cam, T_WC), T_WC.translation(), 6.0);
    }
    requireSameAsPlain(map, plain);
    // The lazily synchronised octree holds the same log-odds.
    const octomap::OcTree& ours = map.octree();
    std::size_t leaves = 0;
    for (auto it = ours.begin_leafs(); it != ours.end_leafs(); ++it) {
      ++leaves;
      const octomap::OcTreeNode* n = plain.search(it.getCoordinate());
      REQUIRE(n != nullptr);
      REQUIRE(n->getLogOdds() == it->getLogOdds());
      REQUIRE(opt.bounds.contains(Vec3(it.getX(), it.getY(), it.getZ())));  // nothing outside V
    }
    REQUIRE(leaves > 0);
  }
}

TEST_CASE("Point clouds: returns beyond r_max become free rays, NaN points are skipped and counted",
          "[map][occupancy]") {
  const InsertionMode mode = GENERATE(InsertionMode::Exact, InsertionMode::Downsampled);
  const OccupancyMapOptions opt = roomOptions(mode);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(0.0, 12.0), y(0.0, 10.0), z(0.0, 3.0);
  std::vector<Vec3> cloud, clean;
  const Vec3 o(5.13, 4.87, 1.52);
  for (int i = 0; i < 3000; ++i) {
    cloud.emplace_back(x(rng), y(rng), z(rng));
    clean.push_back(cloud.back());
    if (i % 100 == 0) cloud.emplace_back(std::nan(""), 1.0, 1.0);
  }
  cloud.emplace_back(1.0, std::numeric_limits<double>::infinity(), 1.0);
  OccupancyMap map(opt);
  const InsertResult r = map.insertPointCloud(cloud, o);
  REQUIRE(r.non_finite == 31);
  REQUIRE(r.points == cloud.size());
  std::size_t beyond = 0;
  for (const Vec3& p : clean) beyond += (p - o).norm() > opt.max_range ? 1 : 0;
  REQUIRE(beyond > 0);
  REQUIRE(r.truncated == beyond);
  REQUIRE(r.hits == clean.size() - beyond);
  if (mode == InsertionMode::Exact) {
    octomap::OcTree plain = plainTree(opt);
    plainInsert(plain, clean, o, opt.max_range);
    requireSameAsPlain(map, plain);
  }

  // One far return: free up to r_max along its ray, its end voxel stays unknown.
  OccupancyMap one(opt);
  const Vec3 far = o + Vec3(1, 0.02, 0.01).normalized() * 9.0;
  const InsertResult r1 = one.insertPointCloud({far}, o);
  REQUIRE(r1.truncated == 1);
  REQUIRE(r1.occupied_updates == 0);
  REQUIRE(one.occupancyAt(far) == Occupancy::Unknown);
  REQUIRE(one.occupancyAt(o + (far - o).normalized() * 5.5) == Occupancy::Free);
  REQUIRE(one.occupancyAt(o + (far - o).normalized() * 6.4) == Occupancy::Unknown);

  // Empty frames are fine.
  const InsertResult r0 = one.insertPointCloud({}, o);
  REQUIRE(r0.points == 0);
  REQUIRE(r0.touched.empty());
}

TEST_CASE("Pixels without a return are cleared only when clear_no_return is set", "[map][occupancy]") {
  OccupancyMapOptions opt = roomOptions(GENERATE(InsertionMode::Exact, InsertionMode::Downsampled));
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 32, 24, 4.0);
  const Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(5.11, 5.07, 1.43), 0.3);
  DepthImage image(32, 24);  // all NaN
  image.at(3, 3) = 0.0f;
  image.at(4, 3) = std::numeric_limits<float>::infinity();
  OccupancyMap off(opt);
  const InsertResult r_off = off.insertDepthImage(image, cam, T_WC);
  REQUIRE(r_off.no_return == 32u * 24u);
  REQUIRE(off.knownCount() == 0);
  opt.clear_no_return = true;
  OccupancyMap on(opt);
  const InsertResult r_on = on.insertDepthImage(image, cam, T_WC);
  REQUIRE(r_on.no_return == 32u * 24u);
  REQUIRE(r_on.truncated == 0);
  REQUIRE(r_on.occupied_updates == 0);
  REQUIRE(r_on.free_updates > 100);
  // Free along the optical axis up to the camera's r_max (4 m, below the map's 6 m), not beyond.
  const Vec3 axis = T_WC.linear().col(2);
  REQUIRE(on.occupancyAt(T_WC.translation() + 3.7 * axis) == Occupancy::Free);
  REQUIRE(on.occupancyAt(T_WC.translation() + 4.4 * axis) == Occupancy::Unknown);
}

TEST_CASE("Both insertion modes count every pixel of a depth frame as offered", "[map][occupancy]") {
  // Exact mode counted only the pixels with a return in InsertResult::points, so points was
  // smaller than hits + truncated + no_return (found by fuzz_integrate).
  const OccupancyMapOptions opt = roomOptions(GENERATE(InsertionMode::Exact, InsertionMode::Downsampled));
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 8, 6, 8.0);
  const Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(5.11, 5.07, 1.43), 0.3);
  DepthImage image(8, 6);  // all NaN: no return
  for (int u = 0; u < 8; ++u) image.at(u, 2) = 2.0f;  // a row of returns within r_max
  image.at(1, 4) = 7.5f;                            // a return beyond the map's 6 m
  OccupancyMap map(opt);
  const InsertResult r = map.insertDepthImage(image, cam, T_WC);
  CHECK(r.points == 48u);
  CHECK(r.hits == 8u);
  CHECK(r.truncated == 1u);
  CHECK(r.no_return == 39u);
  CHECK(r.hits + r.truncated + r.no_return + r.non_finite == r.points);
}

TEST_CASE("Sensor origins and balls beyond OctoMap's key range are refused, the map unchanged", "[map][occupancy]") {
  // A finite origin 3.6e37 m away with a return beside it made the key arithmetic overflow an
  // int (undefined behaviour, found by fuzz_integrate).
  OccupancyMap map(roomOptions(GENERATE(InsertionMode::Exact, InsertionMode::Downsampled)));
  const Vec3 far(3.6e37, 1.0, 1.0);
  REQUIRE_THROWS_WITH(map.insertPointCloud({far + Vec3(1, 0, 0)}, far),
                      Catch::StartsWith("OccupancyMap::insertPointCloud o_W (3.6e+37, 1, 1) is beyond the map's key range"));
  Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(5, 5, 1), 0.0);
  T_WC.translation().x() = 1e7;  // 1e7 m: 3.3e7 voxels of 0.3 m, beyond 16-bit keys
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 8, 6, 4.0);
  DepthImage image(8, 6);
  for (float& d : image.depth) d = 2.0f;
  REQUIRE_THROWS_WITH(map.insertDepthImage(image, cam, T_WC), Catch::Contains("T_WC origin (1e+07, 5, 1) is beyond the map's key range"));
  REQUIRE_THROWS_WITH(map.setFreeSphere(far, 1.0), Catch::Contains("setFreeSphere c_W (3.6e+37, 1, 1) is beyond"));
  REQUIRE_THROWS_WITH(map.setFreeSphere(Vec3(5, 5, 1), 1e30), Catch::Contains("setFreeSphere c_W (5, 5, 1) is beyond"));
  CHECK(map.knownCount() == 0);
  // Within the range, a ball larger than V frees exactly V (and costs V, not the ball).
  const InsertResult all = map.setFreeSphere(Vec3(5, 5, 1), 50.0);
  CHECK(all.free_updates == map.grid().size());
  CHECK(map.knownCount() == map.grid().size());
}

TEST_CASE("A return beyond float's range is a truncated free ray, not an endless traversal", "[map][occupancy]") {
  // A depth of 3e38 through a pixel 5.8 rays wide of the axis is a point beyond FLT_MAX: its
  // float was infinite, the ray's direction NaN, and the traversal walked the whole int range
  // (undefined behaviour, minutes per frame; found by fuzz_integrate).
  OccupancyMap map(roomOptions(GENERATE(InsertionMode::Exact, InsertionMode::Downsampled)));
  const PinholeCamera cam = PinholeCamera::fromFov(2.8, 0.5, 4, 1, 8.0);
  const Eigen::Isometry3d T_WC = cameraPoseFromBody(Vec3(5.11, 5.07, 1.43), 0.0);
  DepthImage image(4, 1);
  image.at(0, 0) = 3.0e38f;
  const InsertResult r = map.insertDepthImage(image, cam, T_WC);
  CHECK(r.truncated == 1u);
  CHECK(r.hits == 0u);
  CHECK(r.no_return == 3u);
  const Vec3 along = (T_WC.linear() * cam.ray(0, 0)).normalized();
  CHECK(map.occupancyAt(T_WC.translation() + 3.0 * along) == Occupancy::Free);  // a free ray (r_max 6 m, V ends at 4.9 m)
  // The same for a cloud point at 1e39 m.
  OccupancyMap cloud(roomOptions(GENERATE(InsertionMode::Exact, InsertionMode::Downsampled)));
  const Vec3 o(5.11, 5.07, 1.43);
  const InsertResult c = cloud.insertPointCloud({Vec3(1e39, 5.07, 1.43)}, o);
  CHECK(c.truncated == 1u);
  CHECK(cloud.occupancyAt(o + Vec3(5.0, 0, 0)) == Occupancy::Free);
  CHECK(cloud.occupancyAt(o + Vec3(6.5, 0, 0)) == Occupancy::Unknown);
}

TEST_CASE("A return a denormal away from the sensor ends its ray at once", "[map][occupancy]") {
  // A depth of 5e-38 from a sensor at the origin: the point is in the next voxel (key -1) while
  // the float length of the ray is 0, and the walk's direction x / 0 sent it on for ever (a
  // segfault once the index wrapped; found by fuzz_integrate).
  OccupancyMap map(roomOptions(GENERATE(InsertionMode::Exact, InsertionMode::Downsampled)));
  const PinholeCamera cam = PinholeCamera::fromFov(1.2, 0.9, 4, 3, 6.0);
  DepthImage image(4, 3);
  image.at(0, 0) = 5.14e-38f;
  const InsertResult r = map.insertDepthImage(image, cam, Eigen::Isometry3d::Identity());
  CHECK(r.hits == 1u);
  CHECK(r.free_updates == 1u);  // the sensor's own voxel, as OctoMap frees it; nothing lies between
  const InsertResult c = map.insertPointCloud({Vec3(-1e-39, -1e-39, 1e-39)}, Vec3::Zero());
  CHECK(c.hits == 1u);
}

TEST_CASE("Nothing outside V is written", "[map][occupancy]") {
  OccupancyMapOptions opt;
  opt.bounds = Aabb{Vec3(0, 0, 0), Vec3(3, 3, 3)};
  opt.insertion = GENERATE(InsertionMode::Exact, InsertionMode::Downsampled);
  OccupancyMap map(opt);
  const Vec3 o(1.51, 1.49, 1.52);
  std::vector<Vec3> cloud;
  for (int i = 0; i < 200; ++i) cloud.push_back(o + Vec3(std::cos(i * 0.1), std::sin(i * 0.1), 0.05 * (i % 7)) * 4.5);
  const InsertResult r = map.insertPointCloud(cloud, o);
  for (const VoxelIndex& v : r.touched) REQUIRE(map.inBounds(v));
  for (const Vec3& p : cloud) REQUIRE(map.occupancyAt(p) == Occupancy::Unknown);
  const octomap::OcTree& tree = map.octree();
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    REQUIRE(opt.bounds.contains(Vec3(it.getX(), it.getY(), it.getZ())));
  REQUIRE(map.knownCount() > 0);
}

TEST_CASE("Bad frames throw naming the problem and leave the map unchanged", "[map][occupancy]") {
  const OccupancyMapOptions opt = roomOptions();
  OccupancyMap map(opt);
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 32, 24, 6.0);
  const auto boxes = test::roomScene(4, 3);
  const Eigen::Isometry3d good = cameraPoseFromBody(Vec3(5.1, 5.2, 1.3), 0.4);
  map.insertDepthImage(test::renderBoxes(boxes, cam, good), cam, good);
  const std::vector<std::uint8_t> before = map.denseStates();
  const std::size_t known = map.knownCount();

  Eigen::Isometry3d nan_pose = good;
  nan_pose.translation().x() = std::nan("");
  const DepthImage image = test::renderBoxes(boxes, cam, good);
  REQUIRE_THROWS_WITH(map.insertDepthImage(image, cam, nan_pose),
                      Catch::Contains("OccupancyMap::insertDepthImage T_WC must be finite"));
  Eigen::Isometry3d inf_pose = good;
  inf_pose.linear()(0, 0) = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(map.insertDepthImage(image, cam, inf_pose), Catch::Contains("T_WC must be finite"));
  Eigen::Isometry3d scaled = good;
  scaled.linear() *= 2.0;
  REQUIRE_THROWS_WITH(map.insertDepthImage(image, cam, scaled), Catch::Contains("T_WC rotation is not a rotation"));
  REQUIRE_THROWS_WITH(map.insertDepthImage(DepthImage(31, 24), cam, good), Catch::Contains("image is 31 x 24"));
  PinholeCamera bad_cam = cam;
  bad_cam.fx = -1.0;
  REQUIRE_THROWS_WITH(map.insertDepthImage(image, bad_cam, good), Catch::Contains("PinholeCamera.fx"));
  REQUIRE_THROWS_WITH(map.insertPointCloud({Vec3(1, 1, 1)}, Vec3(std::nan(""), 1, 1)),
                      Catch::Contains("OccupancyMap::insertPointCloud o_W must be finite, got (nan, 1, 1)"));
  OccupancyMapOptions small = opt;
  small.max_points = 10;
  OccupancyMap capped(small);
  REQUIRE_THROWS_WITH(capped.insertPointCloud(std::vector<Vec3>(11, Vec3(1, 1, 1)), Vec3(2, 2, 1)),
                      Catch::Contains("got 11 points, more than OccupancyMapOptions.max_points = 10"));
  REQUIRE(capped.knownCount() == 0);
  REQUIRE(map.denseStates() == before);
  REQUIRE(map.knownCount() == known);
  REQUIRE_THROWS_WITH(map.isSphereFree(Vec3(1, std::nan(""), 1), 0.3), Catch::Contains("isSphereFree c_W"));
  REQUIRE_THROWS_WITH(map.isSphereFree(Vec3(1, 1, 1), -0.3), Catch::Contains("isSphereFree radius"));
  REQUIRE_THROWS_WITH(map.isCapsuleFree(Vec3(1, 1, 1), Vec3(1, 1, std::nan("")), 0.3),
                      Catch::Contains("isCapsuleFree b_W"));
  REQUIRE_THROWS_WITH(map.setFreeSphere(Vec3(1, 1, 1), std::nan("")), Catch::Contains("setFreeSphere radius"));
}

TEST_CASE("save and load round-trip a .bt file, and bad files are named", "[map][occupancy]") {
  const OccupancyMapOptions opt = roomOptions();
  OccupancyMap map(opt);
  const PinholeCamera cam = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 64, 48, 6.0);
  const auto boxes = test::roomScene(5, 6);
  std::mt19937 rng(5);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Isometry3d T_WC = randomPose(rng);
    map.insertDepthImage(test::renderBoxes(boxes, cam, T_WC), cam, T_WC);
  }
  const std::string path = std::string(REAL_SOURCE_DIR) + "/build/test_map_roundtrip.bt";
  map.save(path);
  OccupancyMap loaded(opt);
  loaded.load(path);
  REQUIRE(loaded.denseStates() == map.denseStates());
  REQUIRE(loaded.knownCount() == map.knownCount());

  const std::string missing = std::string(REAL_SOURCE_DIR) + "/build/no_such_map.bt";
  REQUIRE_THROWS_WITH(loaded.load(missing), Catch::Contains("cannot open '" + missing + "'"));
  REQUIRE_THROWS_WITH(map.save("/nonexistent_dir/x.bt"), Catch::Contains("'/nonexistent_dir/x.bt'"));
  const std::string junk = std::string(REAL_SOURCE_DIR) + "/build/not_a_map.bt";
  std::ofstream(junk) << "hello\n";
  REQUIRE_THROWS_WITH(loaded.load(junk), Catch::Contains("'" + junk + "' is not an OctoMap binary"));
  OccupancyMapOptions fine = opt;
  fine.resolution = 0.2;
  OccupancyMap other(fine);
  REQUIRE_THROWS_WITH(other.load(path), Catch::Contains("has resolution 0.3 m, the map has 0.2 m"));
  REQUIRE(other.knownCount() == 0);
  REQUIRE(loaded.denseStates() == map.denseStates());  // failed loads left it unchanged
  std::remove(path.c_str());
  std::remove(junk.c_str());
}

TEST_CASE("save and load round-trip a map whose resolution needs more than six digits", "[map][occupancy]") {
  // 0.1 + 0.5 / 255 m: OctoMap's header printed it as 0.101961, which load() then refused as a
  // different resolution (fuzz/regressions/integrate/saved_resolution_digits).
  OccupancyMapOptions opt = roomOptions();
  opt.resolution = 0.1 + 0.5 / 255.0;
  OccupancyMap map(opt);
  map.insertPointCloud({Vec3(3.0, 2.0, 1.0), Vec3(5.0, 4.0, 1.5)}, Vec3(1.0, 1.0, 1.0));
  REQUIRE(map.knownCount() > 0);
  const std::string path = std::string(REAL_SOURCE_DIR) + "/build/test_map_digits.bt";
  map.save(path);
  OccupancyMap loaded(opt);
  REQUIRE_NOTHROW(loaded.load(path));
  CHECK(loaded.denseStates() == map.denseStates());
  std::remove(path.c_str());
}

TEST_CASE("setFreeSphere frees the unknown voxels the take-off ball touches and nothing else",
          "[map][occupancy]") {
  const OccupancyMapOptions opt = roomOptions();
  OccupancyMap map(opt);
  const Vec3 c(3.03, 4.11, 1.07);
  // An occupied voxel inside the ball stays occupied.
  map.insertPointCloud({c + Vec3(0.4, 0, 0)}, c + Vec3(-0.5, 0.01, 0.02));
  const VoxelIndex occ = map.voxelOf(c + Vec3(0.4, 0, 0));
  REQUIRE(map.occupancy(occ) == Occupancy::Occupied);
  const InsertResult r = map.setFreeSphere(c, 0.6);
  REQUIRE(map.occupancy(occ) == Occupancy::Occupied);
  REQUIRE(r.changed.size() == r.free_updates);
  REQUIRE_FALSE(map.isSphereFree(c, 0.6));  // the obstacle is still there
  REQUIRE(map.isSphereFree(c - Vec3(0.15, 0, 0), 0.2));
  // Brute force: every touched voxel is known now, and exactly the formerly unknown ones changed.
  std::size_t touched_unknown_before = 0;
  const VoxelIndex lo = map.voxelOf(c.array() - 0.6), hi = map.voxelOf(c.array() + 0.6);
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Vec3 cmin = Vec3(x, y, z) * opt.resolution;
        if (detail::distancePointBox(c, cmin, cmin.array() + opt.resolution) > 0.6) continue;
        REQUIRE(map.occupancy(VoxelIndex(x, y, z)) != Occupancy::Unknown);
        ++touched_unknown_before;
      }
  REQUIRE(r.changed.size() < touched_unknown_before);  // the previously known ones were skipped
}

TEST_CASE("setFreeSphere and the sphere queries use one rule for voxels at distance exactly r",
          "[map][occupancy]") {
  // Radii equal to the distance of some voxel's cube (one, two or three axis gaps), where a
  // sqrt-based distance can round to either side of r. After setFreeSphere(c, r) the same ball
  // must be free for OccupancyMap::isSphereFree and for MapView's brute force (GridMap), and a
  // ball reaching one voxel further must not be (that voxel is still unknown). V holds every
  // ball with room to spare.
  OccupancyMapOptions opt = roomOptions();
  opt.bounds = Aabb{Vec3(-2, -2, -2), Vec3(13, 13, 5)};
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> pos(2.0, 9.0), frac(0.0, 1.0);
  std::uniform_int_distribution<int> off(1, 3), axes(1, 3);
  const double res = opt.resolution;
  int boundary_cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    OccupancyMap map(opt);
    const Vec3 c(pos(rng), pos(rng), 1.0 + frac(rng));
    const VoxelIndex cv = map.voxelOf(c);
    VoxelIndex v = cv;
    const int n_axes = axes(rng);
    for (int a = 0; a < n_axes; ++a) v[a] += off(rng);
    // The squared gaps in the rule's order (y, z, then x).
    const double gy = detail::squaredAxisGap(c.y(), v.y() * res, res), gz = detail::squaredAxisGap(c.z(), v.z() * res, res);
    const double d2 = gy + gz + detail::squaredAxisGap(c.x(), v.x() * res, res);
    const double r = std::sqrt(d2);
    const Vec3 cmin = v.cast<double>() * res;
    if (detail::distancePointBox(c, cmin, cmin.array() + res) != r || r * r != d2) ++boundary_cases;
    const InsertResult set = map.setFreeSphere(c, r);
    REQUIRE(set.free_updates > 0);
    GridMap grid(opt.bounds, res);
    for (const VoxelIndex& t : set.touched) grid.set(t, Occupancy::Free);
    const bool touched_v = detail::ballTouchesVoxel(c, r, v, res);
    REQUIRE(map.occupancy(v) == (touched_v ? Occupancy::Free : Occupancy::Unknown));
    REQUIRE(map.isSphereFree(c, r));
    REQUIRE(grid.isSphereFree(c, r));
    REQUIRE_FALSE(map.isSphereFree(c, r + res));
    REQUIRE_FALSE(grid.isSphereFree(c, r + res));
  }
  // Some trials really sit on the rounding edge (r * r != d2 or sqrt-distance != r).
  CHECK(boundary_cases > 10);
}
