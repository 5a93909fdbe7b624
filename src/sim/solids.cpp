#include "real/sim/solids.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>

namespace real::sim {
namespace {

/// Does the ray p + s d (s > 0) cross the triangle a, b, c? (Möller–Trumbore; a ray in the
/// triangle's plane does not cross it.)
bool rayCrosses(const Vec3& p, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14 * e1.norm() * e2.norm()) return false;
  const Vec3 s = p - a;
  const double u = s.dot(h) / det;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0.0 || u + v > 1.0) return false;
  return e2.dot(q) / det > 0.0;
}

std::size_t trianglesEnd(const World& world, const Shape& shape) {
  return std::min(world.triangles.size(), shape.first_triangle + shape.triangle_count);
}

/// Every edge of the shape's triangles is shared by an even number of them, vertices matched by
/// position (meshes often repeat a vertex per triangle).
bool isClosed(const World& world, const Shape& shape) {
  using Key = std::array<std::int64_t, 3>;
  std::map<Key, int> ids;
  const auto id = [&](const Vec3& v) {
    const Key k{std::llround(v.x() * 1e6), std::llround(v.y() * 1e6), std::llround(v.z() * 1e6)};
    return ids.emplace(k, static_cast<int>(ids.size())).first->second;
  };
  std::map<std::pair<int, int>, int> edges;
  for (std::size_t t = shape.first_triangle; t < trianglesEnd(world, shape); ++t) {
    const Eigen::Vector3i& tri = world.triangles[t];
    const std::array<int, 3> v{id(world.vertices[tri(0)]), id(world.vertices[tri(1)]), id(world.vertices[tri(2)])};
    for (int i = 0; i < 3; ++i) {
      const int a = v[i], b = v[(i + 1) % 3];
      if (a == b) continue;  // a degenerate triangle adds no edge
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (const auto& [edge, n] : edges) {
    if (n % 2 != 0) return false;
  }
  return !edges.empty();
}

bool insideMesh(const World& world, const Shape& shape, const Vec3& p_W) {
  if (!isClosed(world, shape)) return false;
  // Directions with no simple ratio between their components, so that a ray rarely runs
  // through an edge or vertex of an axis-aligned or regular mesh; the majority decides.
  static const std::array<Vec3, 3> directions{Vec3(0.5377, 0.8137, 0.2211).normalized(),
                                              Vec3(-0.7071, 0.3183, 0.6312).normalized(),
                                              Vec3(0.1411, -0.6569, -0.7408).normalized()};
  int odd = 0;
  for (const Vec3& d : directions) {
    int crossings = 0;
    for (std::size_t t = shape.first_triangle; t < trianglesEnd(world, shape); ++t) {
      const Eigen::Vector3i& tri = world.triangles[t];
      if (rayCrosses(p_W, d, world.vertices[tri(0)], world.vertices[tri(1)], world.vertices[tri(2)])) ++crossings;
    }
    odd += crossings % 2;
  }
  return odd >= 2;
}

bool inside(const World& world, const Shape& shape, const Vec3& p_W) {
  const Vec3 p_S = shape.T_WS.inverse() * p_W;
  switch (shape.kind) {
    case Shape::Kind::Box: return (p_S.cwiseAbs().array() < 0.5 * shape.size.array()).all();
    case Shape::Kind::Cylinder:
      return p_S.head<2>().norm() < shape.radius && std::abs(p_S.z()) < 0.5 * shape.length;
    case Shape::Kind::Sphere: return p_S.norm() < shape.radius;
    case Shape::Kind::Plane: return false;
    case Shape::Kind::Mesh: return insideMesh(world, shape, p_W);
  }
  return false;
}

}  // namespace

const Shape* solidContaining(const World& world, const Vec3& p_W) {
  for (const Shape& shape : world.shapes) {
    if (inside(world, shape, p_W)) return &shape;
  }
  return nullptr;
}

}  // namespace real::sim
