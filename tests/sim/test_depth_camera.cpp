#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include <real/sim/depth_camera.hpp>
#include <real/sim/world_builder.hpp>

using real::Vec3;
using real::sim::DepthCamera;
using real::sim::DepthCameraOptions;
using real::sim::RayCaster;
using real::sim::World;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d pose(const Vec3& p, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

/// A wall whose near face is the plane x = `x_face`, large enough to fill any view from x = 0.
World wallAt(double x_face) {
  World w;
  w.name = "wall";
  real::sim::addBox(w, "wall", pose(Vec3(x_face + 0.5, 0, 0)), Vec3(1, 200, 200));
  return w;
}

DepthCameraOptions cameraWithRange(double max_range) {
  DepthCameraOptions o;
  o.camera.max_range = max_range;
  return o;
}

/// Reference: distance along the unit ray to an oriented box (slab method in the box frame),
/// +inf when missed.
double rayBox(const Vec3& o_W, const Vec3& d_W, const Eigen::Isometry3d& T_WS, const Vec3& size) {
  const Vec3 o = T_WS.inverse() * o_W;
  const Vec3 d = T_WS.linear().transpose() * d_W;
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double h = 0.5 * size(i);
    if (std::abs(d(i)) < 1e-15) {
      if (std::abs(o(i)) > h) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (-h - o(i)) / d(i), b = (h - o(i)) / d(i);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

}  // namespace

TEST_CASE("DepthCamera measures depth along the optical axis, not the ray length", "[sim][camera]") {
  // max range 10 m: even the corner rays (length 5 * 1.56 = 7.8 m) return.
  DepthCamera camera(wallAt(5.0), cameraWithRange(10.0));
  const real::DepthImage image = camera.render(real::cameraPoseFromBody(Vec3(0, 0, 0), 0.0));
  REQUIRE(image.width == 160);
  REQUIRE(image.height == 120);
  // Embree works in float: 5 m carries ~5e-7 relative error, so 1e-4 m is generous yet far
  // below the 2.8 m by which the corner's ray length differs from its depth.
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      REQUIRE(real::DepthImage::isReturn(image.at(u, v)));
      REQUIRE(image.at(u, v) == Approx(5.0).margin(1e-4));
    }
  }
  CHECK(image.at(0, 0) == Approx(5.0).margin(1e-4));
  CHECK(image.at(159, 119) == Approx(5.0).margin(1e-4));
}

TEST_CASE("DepthCamera reports no return beyond max range, measured along the ray", "[sim][camera]") {
  const double face = 5.0;
  DepthCamera camera(wallAt(face), cameraWithRange(6.0));
  const real::PinholeCamera& cam = camera.options().camera;
  const real::DepthImage image = camera.render(real::cameraPoseFromBody(Vec3(0, 0, 0), 0.0));
  int returns = 0, misses = 0;
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const double ray_length = face * cam.ray(u, v).norm();
      if (std::abs(ray_length - 6.0) < 1e-3) continue;  // float rounding decides at the boundary
      if (ray_length < 6.0) {
        ++returns;
        REQUIRE(image.at(u, v) == Approx(face).margin(1e-4));
      } else {
        ++misses;
        REQUIRE(std::isnan(image.at(u, v)));
      }
    }
  }
  CHECK(returns > 1000);  // both sides of the range limit are exercised
  CHECK(misses > 1000);

  // A wall entirely beyond range gives an image with no return at all.
  DepthCamera far_camera(wallAt(6.5), cameraWithRange(6.0));
  const real::DepthImage empty = far_camera.render(real::cameraPoseFromBody(Vec3(0, 0, 0), 0.0));
  for (float d : empty.depth) REQUIRE(std::isnan(d));
}

TEST_CASE("DepthCamera matches a brute-force ray-box reference from random poses", "[sim][camera]") {
  World world;
  std::vector<std::pair<Eigen::Isometry3d, Vec3>> boxes;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < 12; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    // One draw per declaration, last argument first: the order in which a call's arguments are
    // evaluated is unspecified (GCC right to left, clang left to right), and the scene must not
    // depend on the compiler. This is GCC's order, in which the test's bounds were measured.
    const double qz = uni(rng), qy = uni(rng), qx = uni(rng), qw = uni(rng);
    T.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    const double tz = 2 * uni(rng), ty = 3 * uni(rng), tx = 3 * uni(rng);
    T.translation() = Vec3(tx, ty, tz);
    const double sz = 0.5 + 2 * std::abs(uni(rng)), sy = 0.5 + 2 * std::abs(uni(rng));
    const double sx = 0.5 + 2 * std::abs(uni(rng));
    const Vec3 size(sx, sy, sz);
    real::sim::addBox(world, "b" + std::to_string(i), T, size);
    boxes.emplace_back(T, size);
  }
  DepthCamera camera(world, cameraWithRange(8.0));
  const real::PinholeCamera& cam = camera.options().camera;
  int compared = 0, hits = 0, disagreements = 0;
  for (int trial = 0; trial < 6; ++trial) {
    // On a circle of radius 7 around the cluster, looking roughly at its centre.
    const double bearing = kPi * uni(rng);
    const Vec3 p(7 * std::cos(bearing), 7 * std::sin(bearing), 2 * uni(rng));
    const double pitch = 0.3 * uni(rng), yaw = bearing + kPi + 0.3 * uni(rng);  // GCC's order, as above
    const Eigen::Isometry3d T_WC = real::cameraPoseFromBody(p, yaw, pitch);
    const real::DepthImage image = camera.render(T_WC);
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const Vec3 ray_C = cam.ray(u, v);
        const Vec3 d_W = T_WC.linear() * ray_C.normalized();
        double t = std::numeric_limits<double>::infinity();
        for (const auto& [T, size] : boxes) t = std::min(t, rayBox(p, d_W, T, size));
        const bool ref_hit = t <= cam.max_range;
        const double ref_depth = t / ray_C.norm();
        const float got = image.at(u, v);
        ++compared;
        hits += ref_hit ? 1 : 0;
        if (ref_hit != real::DepthImage::isReturn(got) || (ref_hit && std::abs(got - ref_depth) > 1e-3)) {
          ++disagreements;
        }
      }
    }
  }
  CHECK(hits > compared / 4);  // the views actually see boxes
  // Float rays that graze a box edge or corner (or meet max range within float rounding) may
  // decide differently from the double reference; such pixels are a vanishing fraction.
  CHECK(disagreements <= compared / 2000);
}

TEST_CASE("DepthCamera noise is seeded Gaussian with the configured sigma", "[sim][camera]") {
  DepthCameraOptions options = cameraWithRange(10.0);
  options.noise_sigma = 0.05;
  options.seed = 42;
  const World world = wallAt(3.0);
  DepthCamera a(world, options), b(world, options);
  const Eigen::Isometry3d T_WC = real::cameraPoseFromBody(Vec3(0, 0, 0), 0.0);
  const real::DepthImage ia = a.render(T_WC);
  CHECK(ia.depth == b.render(T_WC).depth);  // same seed, same first frame
  CHECK(ia.depth != a.render(T_WC).depth);  // the stream advances
  double sum = 0, sq = 0;
  for (float d : ia.depth) {
    sum += d - 3.0;
    sq += (d - 3.0) * (d - 3.0);
  }
  const double n = static_cast<double>(ia.depth.size());
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  // 19,200 samples: the mean's standard error is 0.05 / 139 = 3.6e-4 (bound: 5.5 of them); the
  // sample sigma's relative standard error is 1 / sqrt(2 n) = 0.5 % (bound: 10 of them).
  CHECK(std::abs(mean) < 2e-3);
  CHECK(sd == Approx(0.05).epsilon(0.05));

  // Depth-dependent noise only: sigma = k d^2 = 0.01 * 9 = 0.09 m at 3 m (same bounds as above).
  options.noise_sigma = 0.0;
  options.noise_sigma_quadratic = 0.01;
  const real::DepthImage iq = DepthCamera(world, options).render(T_WC);
  sum = sq = 0;
  for (float d : iq.depth) {
    sum += d - 3.0;
    sq += (d - 3.0) * (d - 3.0);
  }
  CHECK(std::abs(sum / n) < 4e-3);
  CHECK(std::sqrt(sq / n - (sum / n) * (sum / n)) == Approx(0.09).epsilon(0.05));
}

TEST_CASE("RayCaster raycast and lineOfSight agree with a box at a known place", "[sim][camera]") {
  World world;
  real::sim::addBox(world, "b", pose(Vec3(3, 0, 0)), Vec3(2, 2, 2));  // faces at x = 2 and 4
  const RayCaster caster(world);
  CHECK(caster.triangleCount() == 12);
  const real::sim::RayHit hit = caster.raycast(Vec3(0, 0.5, 0.5), Vec3(2, 0, 0), 10.0);
  REQUIRE(hit.hit);
  CHECK(hit.distance == Approx(2.0).margin(1e-5));
  CHECK((hit.p_W - Vec3(2, 0.5, 0.5)).norm() < 1e-5);
  CHECK_FALSE(caster.raycast(Vec3(0, 0.5, 0.5), Vec3(1, 0, 0), 1.99).hit);  // stops short of the face
  CHECK_FALSE(caster.raycast(Vec3(0, 1.5, 0), Vec3(1, 0, 0), 10.0).hit);    // passes beside
  CHECK_FALSE(caster.lineOfSight(Vec3(0, 0, 0), Vec3(6, 0, 0)));
  CHECK(caster.lineOfSight(Vec3(0, 0, 0), Vec3(1.9, 0, 0)));
  CHECK(caster.lineOfSight(Vec3(0, 1.5, 0), Vec3(6, 1.5, 0)));
}

TEST_CASE("RayCaster and DepthCamera reject bad input naming it", "[sim][camera]") {
  REQUIRE_THROWS_WITH(RayCaster(World{}), Catch::Contains("has no triangles"));
  const World world = wallAt(5.0);
  const RayCaster caster(world);
  REQUIRE_THROWS_WITH(caster.raycast(Vec3(0, 0, 0), Vec3::Zero(), 1.0), Catch::Contains("direction_W must be non-zero"));
  REQUIRE_THROWS_WITH(caster.raycast(Vec3(std::nan(""), 0, 0), Vec3::UnitX(), 1.0),
                      Catch::Contains("origin_W must be finite"));
  REQUIRE_THROWS_WITH(caster.raycast(Vec3::Zero(), Vec3::UnitX(), -1.0), Catch::Contains("max_distance must be >= 0, got -1"));

  DepthCameraOptions bad;
  bad.noise_sigma = -0.1;
  REQUIRE_THROWS_WITH(DepthCamera(caster, bad), Catch::Contains("DepthCameraOptions.noise_sigma must be >= 0, got -0.1"));
  bad = DepthCameraOptions{};
  bad.camera.max_range = 0.0;
  REQUIRE_THROWS_WITH(DepthCamera(caster, bad), Catch::Contains("PinholeCamera.max_range must be > 0"));

  DepthCamera camera(caster);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().x() = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(camera.render(T), Catch::Contains("T_WC must be finite"));
  T = Eigen::Isometry3d::Identity();
  T.linear() *= 2.0;
  REQUIRE_THROWS_WITH(camera.render(T), Catch::Contains("rigid"));
}
