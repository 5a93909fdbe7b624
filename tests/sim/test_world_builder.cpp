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

namespace {
/// Signed volume by the divergence theorem: the analytic volume only when every triangle is
/// wound counter-clockwise seen from outside.
double signedVolume(const World& w, const Vec3& inside) {
  double volume = 0.0;
  for (const auto& t : w.triangles) {
    const Vec3 &a = w.vertices[t(0)], &b = w.vertices[t(1)], &c = w.vertices[t(2)];
    volume += (a - inside).dot((b - inside).cross(c - inside)) / 6.0;
  }
  return volume;
}
}  // namespace

TEST_CASE("Curved primitives and planes are triangulated outward at their pose", "[sim][world_builder]") {
  constexpr double kPi = 3.14159265358979323846;
  Eigen::Isometry3d T_WS = Eigen::Isometry3d::Identity();
  T_WS.linear() = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  T_WS.translation() = Vec3(1, -2, 3);

  World cyl;
  real::sim::addCylinder(cyl, "c", T_WS, 0.5, 2.0, 16);
  // An inscribed 16-gon prism: area (n / 2) r^2 sin(2 pi / n) times the length (1e-12: roundings).
  CHECK(signedVolume(cyl, T_WS.translation()) == Approx(8 * 0.25 * std::sin(2 * kPi / 16) * 2.0).epsilon(1e-12));
  for (const Vec3& v : cyl.vertices) {
    const Vec3 p_S = T_WS.inverse() * v;
    const double rho = std::hypot(p_S.x(), p_S.y());
    CHECK((rho == Approx(0.5).margin(1e-12) || rho < 1e-12));
    CHECK(std::abs(p_S.z()) == Approx(1.0));
  }

  World ball;
  real::sim::addSphere(ball, "s", T_WS, 0.7, 32);
  for (const Vec3& v : ball.vertices) CHECK((v - T_WS.translation()).norm() == Approx(0.7).epsilon(1e-12));
  // Inscribed: below the true volume, by less than the 1 - cos(pi / 16) shrink applied three times.
  const double v_true = 4.0 / 3.0 * kPi * std::pow(0.7, 3);
  const double v_mesh = signedVolume(ball, T_WS.translation());
  CHECK(v_mesh < v_true);
  CHECK(v_mesh > v_true * std::pow(std::cos(kPi / 16), 3));

  World plane;
  real::sim::addPlane(plane, "p", T_WS, Eigen::Vector2d(2, 4));
  REQUIRE(plane.triangles.size() == 2);
  double area = 0.0;
  for (const auto& t : plane.triangles) {
    const Vec3 n = (plane.vertices[t(1)] - plane.vertices[t(0)]).cross(plane.vertices[t(2)] - plane.vertices[t(0)]);
    area += 0.5 * n.norm();
    CHECK(n.normalized().dot(T_WS.linear().col(2)) == Approx(1.0));  // faces S's +z
  }
  CHECK(area == Approx(8.0));
}

TEST_CASE("addMesh keeps the given triangles and rejects bad ones unchanged", "[sim][world_builder]") {
  World world;
  const std::vector<Vec3> v{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  real::sim::addMesh(world, "m", Eigen::Isometry3d(Eigen::Translation3d(0, 0, 2)), v, {Eigen::Vector3i(0, 1, 2)});
  CHECK(world.vertices[2] == Vec3(0, 1, 2));
  REQUIRE_THROWS_WITH(real::sim::addMesh(world, "bad", Eigen::Isometry3d::Identity(), v, {Eigen::Vector3i(0, 1, 3)}),
                      "mesh 'bad' triangle 0 indexes (0, 1, 3) outside its 3 vertices");
  REQUIRE_THROWS_WITH(real::sim::addMesh(world, "none", Eigen::Isometry3d::Identity(), v, {}), "mesh 'none' has no triangles");
  REQUIRE_THROWS_WITH(real::sim::addCylinder(world, "c", Eigen::Isometry3d::Identity(), 1.0, 1.0, 2),
                      "shape 'c' segments must be in 3..1024, got 2");
  CHECK(world.vertices.size() == 3);
  CHECK(world.shapes.size() == 1);
}
