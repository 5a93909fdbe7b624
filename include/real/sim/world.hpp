#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "real/core/types.hpp"

namespace real::sim {

/// One collision shape of a world, as loaded (kept for tests, pictures and exact primitives).
struct Shape {
  enum class Kind { Box, Cylinder, Sphere, Plane, Mesh };
  Kind kind = Kind::Box;
  std::string name;                                    ///< scoped, e.g. "smaze2d::w1::link::collision"
  Eigen::Isometry3d T_WS = Eigen::Isometry3d::Identity();  ///< shape frame in the world
  Vec3 size = Vec3::Zero();   ///< [m] Box: edge lengths; Plane: (x, y, 0) extent
  double radius = 0.0;        ///< [m] Cylinder, Sphere
  double length = 0.0;        ///< [m] Cylinder, along its z
  std::size_t first_triangle = 0;  ///< this shape's triangles in World::triangles
  std::size_t triangle_count = 0;
};

/// A world as the simulator sees it: collision geometry only, every shape triangulated into one
/// soup in the world frame (so the camera, collision checking and ground truth all see exactly
/// the same surfaces).
struct World {
  std::string name;
  std::vector<Vec3> vertices;                  ///< [m] world frame
  std::vector<Eigen::Vector3i> triangles;      ///< indices into vertices
  std::vector<Shape> shapes;
  std::vector<std::string> warnings;           ///< ignorable parts that were skipped, with names

  /// Bounding box of all vertices (throws real::Error on an empty world).
  Aabb boundingBox() const {
    real::detail::require(!vertices.empty(), "World '" + name + "' has no geometry");
    Aabb b{vertices.front(), vertices.front()};
    for (const Vec3& v : vertices) {
      b.min = b.min.cwiseMin(v);
      b.max = b.max.cwiseMax(v);
    }
    return b;
  }
};

}  // namespace real::sim
