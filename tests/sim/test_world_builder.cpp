#include <catch2/catch.hpp>

#include <cmath>

#include "real/sim/world_builder.hpp"

using real::Aabb;
using real::Vec3;
using real::sim::World;

TEST_CASE("addBox triangulates a turned box with outward normals", "[sim][world_builder]") {
  World world;
  const Vec3 center(1.0, -2.0, 0.5), size(4.0, 0.4, 3.0);
  const double yaw = 0.7;
  real::sim::addBox(world, center, size, yaw, "wall");
  REQUIRE(world.vertices.size() == 8);
  REQUIRE(world.triangles.size() == 12);
  REQUIRE(world.shapes.size() == 1);
  CHECK(world.shapes[0].name == "wall");
  CHECK(world.shapes[0].first_triangle == 0);
  CHECK(world.shapes[0].triangle_count == 12);

  // Every vertex is a corner: in the box frame its coordinates are +-size/2 (1e-12: a handful
  // of roundings of numbers of order 1).
  const Eigen::Isometry3d T_SW = world.shapes[0].T_WS.inverse();
  for (const Vec3& v : world.vertices) {
    const Vec3 local = T_SW * v;
    CHECK((local.cwiseAbs() - 0.5 * size).cwiseAbs().maxCoeff() < 1e-12);
  }
  // Total area is the box's surface and the divergence theorem gives +volume only when every
  // triangle is wound counter-clockwise seen from outside.
  double area = 0.0, volume = 0.0;
  for (const auto& t : world.triangles) {
    const Vec3 &a = world.vertices[t(0)], &b = world.vertices[t(1)], &c = world.vertices[t(2)];
    const Vec3 n = (b - a).cross(c - a);
    area += 0.5 * n.norm();
    volume += (a - center).dot((b - center).cross(c - center)) / 6.0;
    CHECK(n.dot((a + b + c) / 3.0 - center) > 0.0);
  }
  const double expected_area = 2.0 * (size.x() * size.y() + size.y() * size.z() + size.z() * size.x());
  CHECK(area == Approx(expected_area).epsilon(1e-12));
  CHECK(volume == Approx(size.prod()).epsilon(1e-12));
}

TEST_CASE("addClosedRoom walls bound the interior exactly", "[sim][world_builder]") {
  World world;
  const Aabb interior{Vec3(0, 0, 0), Vec3(4, 3, 2)};
  real::sim::addClosedRoom(world, interior, 0.5);
  REQUIRE(world.shapes.size() == 6);
  REQUIRE(world.triangles.size() == 72);
  const Aabb box = world.boundingBox();
  CHECK((box.min - Vec3(-0.5, -0.5, -0.5)).norm() < 1e-12);
  CHECK((box.max - Vec3(4.5, 3.5, 2.5)).norm() < 1e-12);
}

TEST_CASE("addBox rejects bad sizes and poses", "[sim][world_builder]") {
  World world;
  REQUIRE_THROWS_WITH(real::sim::addBox(world, Vec3::Zero(), Vec3(1, 0, 1)),
                      "addBox size(1) must be > 0, got 0");
  REQUIRE_THROWS_WITH(real::sim::addBox(world, Vec3(NAN, 0, 0), Vec3::Ones()),
                      Catch::StartsWith("addBox center_W must be finite"));
  REQUIRE_THROWS_WITH(real::sim::addClosedRoom(world, Aabb{Vec3::Zero(), Vec3::Ones()}, -1.0),
                      "addClosedRoom thickness must be > 0, got -1");
  CHECK(world.vertices.empty());  // nothing half-added
}
