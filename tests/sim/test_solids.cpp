// solidContaining(): the inside of a world's closed solids, which a distance test cannot see.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "real/sim/collision.hpp"
#include "real/sim/solids.hpp"
#include "real/sim/world_builder.hpp"

using real::Vec3;
using namespace real::sim;

namespace {

Eigen::Isometry3d at(const Vec3& p, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = p;
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  return T;
}

/// A unit cube [0, 1]^3 as a mesh: shared vertices, or three of its own per triangle (as STL
/// files give them); `open` leaves out the top face.
void addCubeMesh(World& world, const std::string& name, const Vec3& origin, bool shared, bool open) {
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back((i & 1) ? 1.0 : 0.0, (i & 2) ? 1.0 : 0.0, (i & 4) ? 1.0 : 0.0);
  std::vector<Eigen::Vector3i> faces{{0, 2, 3}, {0, 3, 1}, {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3},
                                     {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  if (!open) faces.insert(faces.end(), {{4, 5, 7}, {4, 7, 6}});
  if (shared) {
    addMesh(world, name, at(origin), corners, faces);
    return;
  }
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> t;
  for (const auto& f : faces) {
    const int base = static_cast<int>(v.size());
    for (int k = 0; k < 3; ++k) v.push_back(corners[static_cast<std::size_t>(f(k))]);
    t.emplace_back(base, base + 1, base + 2);
  }
  addMesh(world, name, at(origin), v, t);
}

std::string nameAt(const World& world, const Vec3& p) {
  const Shape* s = solidContaining(world, p);
  return s ? s->name : std::string("none");
}

}  // namespace

TEST_CASE("The centre of a thick block is inside it, though far from every surface", "[sim][solids]") {
  World world;
  addBox(world, "block", at(Vec3(6, 6, 1.4)), Vec3(4, 4, 2.8));
  const Vec3 centre(6, 6, 1.4);
  // What the simulator's distance tests see: 1.4 m of clearance, more than any vehicle's.
  const CollisionChecker collision(world);
  REQUIRE(collision.distance(centre) == Approx(1.4));
  REQUIRE_FALSE(collision.sphereCollides(centre, 0.5));
  CHECK(nameAt(world, centre) == "block");
  CHECK(nameAt(world, Vec3(7.99, 4.01, 0.01)) == "block");
  CHECK(nameAt(world, Vec3(8.0, 6.0, 1.0)) == "none");  // on a face: not inside
  CHECK(nameAt(world, Vec3(8.01, 6.0, 1.0)) == "none");
  CHECK(nameAt(world, Vec3(6, 6, 2.81)) == "none");
}

TEST_CASE("Primitives are tested exactly in their own frames", "[sim][solids]") {
  World world;
  addBox(world, "turned", at(Vec3(0, 0, 0), 0.25 * M_PI), Vec3(2, 0.2, 1));  // a diagonal slab
  addCylinder(world, "pillar", at(Vec3(10, 0, 0)), 0.5, 3.0);
  addSphere(world, "ball", at(Vec3(0, 10, 0)), 1.0);
  addPlane(world, "floor", at(Vec3(0, 0, -5)), Eigen::Vector2d(100, 100));
  CHECK(nameAt(world, Vec3(0.6, 0.6, 0)) == "turned");   // along the diagonal, 0.85 m out
  CHECK(nameAt(world, Vec3(0.6, -0.6, 0)) == "none");    // across it
  CHECK(nameAt(world, Vec3(10.49, 0, 1.49)) == "pillar");
  CHECK(nameAt(world, Vec3(10.36, 0.36, 0)) == "none");  // 0.509 m from the axis
  CHECK(nameAt(world, Vec3(10, 0, 1.51)) == "none");     // above the top cap
  CHECK(nameAt(world, Vec3(0.57, 10.57, 0.57)) == "ball");  // 0.987 m from the centre
  CHECK(nameAt(world, Vec3(0.58, 10.58, 0.58)) == "none");  // 1.005 m
  CHECK(nameAt(world, Vec3(3, 3, -5)) == "none");        // a plane has no inside
}

TEST_CASE("A closed mesh has an inside, an open one none", "[sim][solids]") {
  // Against the exact answer for the unit cube, at random points in and around it.
  for (const bool shared : {true, false}) {
    World closed, open;
    addCubeMesh(closed, "cube", Vec3(2, 3, 4), shared, false);
    addCubeMesh(open, "cup", Vec3(2, 3, 4), shared, true);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    int inside = 0;
    for (int i = 0; i < 400; ++i) {
      const Vec3 q(u(rng), u(rng), u(rng));
      const bool truth = (q.array() > 0.0).all() && (q.array() < 1.0).all();
      INFO("shared " << shared << ", q " << q.transpose());
      CHECK((solidContaining(closed, q + Vec3(2, 3, 4)) != nullptr) == truth);
      CHECK(solidContaining(open, q + Vec3(2, 3, 4)) == nullptr);
      inside += truth ? 1 : 0;
    }
    CHECK(inside > 40);  // the sample did test the inside
  }
}
