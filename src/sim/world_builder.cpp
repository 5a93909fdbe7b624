#include "real/sim/world_builder.hpp"

#include <cmath>

#include "real/core/error.hpp"

namespace real::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

void requirePose(const Eigen::Isometry3d& T_WS, const std::string& name) {
  real::detail::requireFinite(T_WS.matrix(), "shape '" + name + "' pose T_WS");
}

void requireSegments(int segments, const std::string& name) {
  real::detail::require(segments >= 3 && segments <= 1024,
                  "shape '" + name + "' segments must be in 3..1024, got " + std::to_string(segments));
}

/// Appends the shape's own vertices (in S) and triangles (indices local to them) to the world.
void append(World& world, Shape shape, const Eigen::Isometry3d& T_WS,
            const std::vector<Vec3>& vertices_S, const std::vector<Eigen::Vector3i>& triangles) {
  const int base = static_cast<int>(world.vertices.size());
  world.vertices.reserve(world.vertices.size() + vertices_S.size());
  for (const Vec3& p_S : vertices_S) world.vertices.push_back(T_WS * p_S);
  shape.T_WS = T_WS;
  shape.first_triangle = world.triangles.size();
  shape.triangle_count = triangles.size();
  world.triangles.reserve(world.triangles.size() + triangles.size());
  for (const Eigen::Vector3i& t : triangles) world.triangles.emplace_back(t.array() + base);
  world.shapes.push_back(std::move(shape));
}

/// Two triangles of the quad a-b-c-d (counter-clockwise seen from outside).
void quad(std::vector<Eigen::Vector3i>& tris, int a, int b, int c, int d) {
  tris.emplace_back(a, b, c);
  tris.emplace_back(a, c, d);
}

}  // namespace

void addBox(World& world, const std::string& name, const Eigen::Isometry3d& T_WS, const Vec3& size) {
  requirePose(T_WS, name);
  for (int i = 0; i < 3; ++i) {
    real::detail::requirePositive(size(i), "box '" + name + "' size(" + std::to_string(i) + ")");
  }
  const Vec3 h = 0.5 * size;
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) {  // bit 0: x, bit 1: y, bit 2: z
    v.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  std::vector<Eigen::Vector3i> t;
  quad(t, 0, 2, 3, 1);  // -z
  quad(t, 4, 5, 7, 6);  // +z
  quad(t, 0, 1, 5, 4);  // -y
  quad(t, 2, 6, 7, 3);  // +y
  quad(t, 0, 4, 6, 2);  // -x
  quad(t, 1, 3, 7, 5);  // +x
  Shape s;
  s.kind = Shape::Kind::Box;
  s.name = name;
  s.size = size;
  append(world, std::move(s), T_WS, v, t);
}

void addCylinder(World& world, const std::string& name, const Eigen::Isometry3d& T_WS, double radius,
                 double length, int segments) {
  requirePose(T_WS, name);
  real::detail::requirePositive(radius, "cylinder '" + name + "' radius");
  real::detail::requirePositive(length, "cylinder '" + name + "' length");
  requireSegments(segments, name);
  std::vector<Vec3> v;
  const double hz = 0.5 * length;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * kPi * i / segments;
    v.emplace_back(radius * std::cos(a), radius * std::sin(a), -hz);
    v.emplace_back(radius * std::cos(a), radius * std::sin(a), hz);
  }
  const int bottom = static_cast<int>(v.size());
  v.emplace_back(0.0, 0.0, -hz);
  v.emplace_back(0.0, 0.0, hz);
  std::vector<Eigen::Vector3i> t;
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    quad(t, 2 * i, 2 * j, 2 * j + 1, 2 * i + 1);
    t.emplace_back(bottom, 2 * j, 2 * i);
    t.emplace_back(bottom + 1, 2 * i + 1, 2 * j + 1);
  }
  Shape s;
  s.kind = Shape::Kind::Cylinder;
  s.name = name;
  s.radius = radius;
  s.length = length;
  append(world, std::move(s), T_WS, v, t);
}

void addSphere(World& world, const std::string& name, const Eigen::Isometry3d& T_WS, double radius,
               int segments) {
  requirePose(T_WS, name);
  real::detail::requirePositive(radius, "sphere '" + name + "' radius");
  requireSegments(segments, name);
  const int rings = std::max(2, segments / 2);
  std::vector<Vec3> v;
  v.emplace_back(0.0, 0.0, -radius);  // south pole
  for (int r = 1; r < rings; ++r) {
    const double polar = kPi * r / rings;  // from the south pole
    for (int i = 0; i < segments; ++i) {
      const double a = 2.0 * kPi * i / segments;
      v.emplace_back(radius * std::sin(polar) * std::cos(a), radius * std::sin(polar) * std::sin(a),
                     -radius * std::cos(polar));
    }
  }
  const int north = static_cast<int>(v.size());
  v.emplace_back(0.0, 0.0, radius);
  auto ring = [segments](int r, int i) { return 1 + (r - 1) * segments + (i % segments); };
  std::vector<Eigen::Vector3i> t;
  for (int i = 0; i < segments; ++i) {
    t.emplace_back(0, ring(1, i + 1), ring(1, i));
    for (int r = 1; r + 1 < rings; ++r) quad(t, ring(r, i), ring(r, i + 1), ring(r + 1, i + 1), ring(r + 1, i));
    t.emplace_back(north, ring(rings - 1, i), ring(rings - 1, i + 1));
  }
  Shape s;
  s.kind = Shape::Kind::Sphere;
  s.name = name;
  s.radius = radius;
  append(world, std::move(s), T_WS, v, t);
}

void addPlane(World& world, const std::string& name, const Eigen::Isometry3d& T_WS,
              const Eigen::Vector2d& size) {
  requirePose(T_WS, name);
  real::detail::requirePositive(size.x(), "plane '" + name + "' size.x");
  real::detail::requirePositive(size.y(), "plane '" + name + "' size.y");
  const double hx = 0.5 * size.x();
  const double hy = 0.5 * size.y();
  const std::vector<Vec3> v{Vec3(-hx, -hy, 0), Vec3(hx, -hy, 0), Vec3(hx, hy, 0), Vec3(-hx, hy, 0)};
  std::vector<Eigen::Vector3i> t;
  quad(t, 0, 1, 2, 3);
  Shape s;
  s.kind = Shape::Kind::Plane;
  s.name = name;
  s.size = Vec3(size.x(), size.y(), 0.0);
  append(world, std::move(s), T_WS, v, t);
}

void addMesh(World& world, const std::string& name, const Eigen::Isometry3d& T_WS,
             const std::vector<Vec3>& vertices_S, const std::vector<Eigen::Vector3i>& triangles) {
  requirePose(T_WS, name);
  real::detail::require(!triangles.empty(), "mesh '" + name + "' has no triangles");
  for (std::size_t i = 0; i < vertices_S.size(); ++i) {
    real::detail::requireFinite(vertices_S[i], "mesh '" + name + "' vertex " + std::to_string(i));
  }
  const int n = static_cast<int>(vertices_S.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const Eigen::Vector3i& t = triangles[i];
    real::detail::require((t.array() >= 0).all() && (t.array() < n).all(),
                    "mesh '" + name + "' triangle " + std::to_string(i) + " indexes " +
                        real::detail::toString(t) + " outside its " + std::to_string(n) + " vertices");
  }
  Shape s;
  s.kind = Shape::Kind::Mesh;
  s.name = name;
  append(world, std::move(s), T_WS, vertices_S, triangles);
}

}  // namespace real::sim
