#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "real/sim/collision.hpp"
#include "real/sim/world_builder.hpp"

using real::Vec3;
using real::sim::CollisionChecker;
using real::sim::CollisionOptions;
using real::sim::CollisionStatus;
using real::sim::World;

namespace {

// Reference: distance from p to the solid box (centre, size, yaw about z); 0 inside.
double distanceToBox(const Vec3& p, const Vec3& center, const Vec3& size, double yaw) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 local = R.transpose() * (p - center);
  return (local.cwiseAbs() - 0.5 * size).cwiseMax(Vec3::Zero()).norm();
}

World unitBox() {
  World world;
  real::sim::addBox(world, Vec3::Zero(), Vec3(2, 2, 2));  // faces at +-1
  return world;
}

}  // namespace

TEST_CASE("Sphere collision fires exactly when the sphere touches a box", "[sim][collision]") {
  const CollisionChecker checker(unitBox());
  const double r = 0.5;
  // Exactly touching the +x face (1.5 - 1 = 0.5 is exact in binary) counts as a collision.
  CHECK(checker.sphereCollides(Vec3(1.5, 0.2, -0.3), r));
  // 1e-9 m either side of the threshold: FCL's own slack is one machine epsilon (2e-16).
  CHECK(checker.sphereCollides(Vec3(1.5 - 1e-9, 0.2, -0.3), r));
  CHECK_FALSE(checker.sphereCollides(Vec3(1.5 + 1e-9, 0.2, -0.3), r));
  // Near an edge and a corner the closest point is the edge / corner itself.
  const double edge = 1.0 + r / std::sqrt(2.0);
  CHECK(checker.sphereCollides(Vec3(edge - 1e-9, edge - 1e-9, 0.0), r));
  CHECK_FALSE(checker.sphereCollides(Vec3(edge + 1e-9, edge + 1e-9, 0.0), r));
  const double corner = 1.0 + r / std::sqrt(3.0);
  CHECK(checker.sphereCollides(Vec3::Constant(corner - 1e-9), r));
  CHECK_FALSE(checker.sphereCollides(Vec3::Constant(corner + 1e-9), r));
  // The triangles are the surface only: a sphere strictly inside the box touches nothing.
  CHECK_FALSE(checker.sphereCollides(Vec3::Zero(), 0.5));
}

TEST_CASE("Sphere collision and distance match a brute-force box reference", "[sim][collision]") {
  World world;
  const Vec3 center(3.0, -1.0, 1.5), size(4.0, 0.4, 3.0);
  const double yaw = 0.6;
  real::sim::addBox(world, center, size, yaw);
  const CollisionChecker checker(world);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p = center + Vec3(u(rng), u(rng), u(rng));
    const double d = distanceToBox(p, center, size, yaw);
    if (d == 0.0) continue;  // inside the solid: the surface-only world differs by design
    ++checked;
    // 1e-9: FCL's point-triangle distance is a few roundings off the analytic one.
    REQUIRE(checker.distance(p) == Approx(d).margin(1e-9));
    const double r = 0.8;
    if (std::abs(d - r) > 1e-9) REQUIRE(checker.sphereCollides(p, r) == (d < r));
  }
  CHECK(checked > 1000);
}

TEST_CASE("Capsule and line of sight see a wall between two points", "[sim][collision]") {
  World world;
  real::sim::addBox(world, Vec3(0, 0, 1), Vec3(0.2, 4, 2));  // wall x in [-0.1, 0.1], y +-2
  const CollisionChecker checker(world);
  CHECK_FALSE(checker.lineOfSight(Vec3(-2, 0, 1), Vec3(2, 0, 1)));
  CHECK(checker.lineOfSight(Vec3(-2, 2.5, 1), Vec3(2, 2.5, 1)));     // passes beside the wall
  CHECK(checker.lineOfSight(Vec3(-2, 0, 1), Vec3(-0.11, 0, 1)));     // stops short of it
  CHECK_FALSE(checker.lineOfSight(Vec3(-2, 0, 1), Vec3(-0.1, 0, 1)));  // ends on its face
  // A capsule passing the wall's end (y = 2) at clearance r +- 1e-6: GJK's tolerance is ~1e-8.
  const double r = 0.3;
  CHECK(checker.capsuleCollides(Vec3(-2, 2 + r - 1e-6, 1), Vec3(2, 2 + r - 1e-6, 1), r));
  CHECK_FALSE(checker.capsuleCollides(Vec3(-2, 2 + r + 1e-6, 1), Vec3(2, 2 + r + 1e-6, 1), r));
}

TEST_CASE("checkPath cannot tunnel through a thin wall at coarse samples", "[sim][collision]") {
  World world;
  real::sim::addBox(world, Vec3(5, 0, 1), Vec3(0.05, 4, 2));  // 5 cm wall, face at x = 4.975
  CollisionOptions options;
  options.radius = 0.25;
  const CollisionChecker checker(world, options);
  // 3.5 m/s sampled once a second: samples at x = 0, 3.5, 7 straddle the wall.
  const std::vector<Vec3> path{Vec3(0, 0, 1), Vec3(3.5, 0, 1), Vec3(7, 0, 1)};
  const std::vector<double> times{0.0, 1.0, 2.0};
  const auto hit = checker.checkPath(path, times);
  REQUIRE(hit.status == CollisionStatus::Collision);
  CHECK(hit.segment == 1);
  // First touch: centre at the face minus the radius; bisection plus GJK slack stay < 1e-6 m.
  const double x_touch = 4.975 - 0.25;
  CHECK(hit.p_W.x() == Approx(x_touch).margin(1e-6));
  CHECK(hit.time == Approx(x_touch / 3.5).margin(1e-6));
  // The same path stopping 1 mm before first touch is clear.
  const auto clear = checker.checkPath({Vec3(0, 0, 1), Vec3(x_touch - 1e-3, 0, 1)}, {0.0, 1.0});
  CHECK(clear.status == CollisionStatus::Clear);
  // A start already touching the wall is a collision at the start.
  const auto start = checker.checkPath({Vec3(4.9, 0, 1)}, {3.0});
  CHECK(start.status == CollisionStatus::Collision);
  CHECK(start.time == 3.0);
}

TEST_CASE("An empty world never collides", "[sim][collision]") {
  const CollisionChecker checker(World{});
  CHECK_FALSE(checker.sphereCollides(Vec3::Zero(), 10.0));
  CHECK(checker.lineOfSight(Vec3::Zero(), Vec3::Ones()));
  CHECK(std::isinf(checker.distance(Vec3::Zero())));
}

TEST_CASE("Collision checks reject bad input", "[sim][collision]") {
  CollisionOptions bad;
  bad.max_step = 0.0;
  REQUIRE_THROWS_WITH(CollisionChecker(World{}, bad), "CollisionOptions.max_step must be > 0, got 0");
  World broken = unitBox();
  broken.triangles.emplace_back(0, 1, 99);
  REQUIRE_THROWS_WITH(CollisionChecker(broken),
                      "World triangle 12 indexes a missing vertex: (0, 1, 99)");
  const CollisionChecker checker(unitBox());
  REQUIRE_THROWS_WITH(checker.sphereCollides(Vec3(0, NAN, 0), 1.0),
                      Catch::StartsWith("sphereCollides c_W must be finite"));
  REQUIRE_THROWS_WITH(checker.sphereCollides(Vec3::Zero(), -1.0),
                      "sphereCollides radius must be >= 0, got -1");
  REQUIRE_THROWS_WITH(checker.checkPath({Vec3::Zero()}, {}),
                      "checkPath: path_W has 1 positions but times has 0");
  REQUIRE_THROWS_WITH(checker.checkPath({Vec3(5, 0, 0), Vec3(6, 0, 0)}, {1.0, 0.5}),
                      "checkPath times must not decrease, got 1 then 0.5 at index 1");
}
