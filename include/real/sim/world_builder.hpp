#pragma once

#include <array>
#include <utility>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// Appends a box of edge lengths `size` [m], centred at `center_W` and turned by `yaw` [rad]
/// about +z, to `world`: 8 vertices, 12 triangles wound counter-clockwise seen from outside
/// (outward normals), and a Shape of Kind::Box that records them. Meant for hand-built worlds in
/// tests and built-in scenarios; loaded worlds come from the SDF loader.
/// Throws real::Error on a non-finite centre or yaw, or a size that is not > 0 on every axis.
inline void addBox(World& world, const Vec3& center_W, const Vec3& size, double yaw = 0.0,
                   const std::string& name = "") {
  detail::requireFinite(center_W, "addBox center_W");
  detail::requireFinite(yaw, "addBox yaw");
  for (int i = 0; i < 3; ++i) detail::requirePositive(size(i), "addBox size(" + std::to_string(i) + ")");

  Shape shape;
  shape.kind = Shape::Kind::Box;
  shape.name = name.empty() ? "box" + std::to_string(world.shapes.size()) : name;
  shape.T_WS = Eigen::Isometry3d::Identity();
  shape.T_WS.translation() = center_W;
  shape.T_WS.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  shape.size = size;
  shape.first_triangle = world.triangles.size();
  shape.triangle_count = 12;

  // Corner c has local coordinates (+-x, +-y, +-z) / 2 with bit 0 -> x, bit 1 -> y, bit 2 -> z.
  const int base = static_cast<int>(world.vertices.size());
  for (int c = 0; c < 8; ++c) {
    const Vec3 local((c & 1 ? 0.5 : -0.5) * size.x(), (c & 2 ? 0.5 : -0.5) * size.y(),
                     (c & 4 ? 0.5 : -0.5) * size.z());
    world.vertices.push_back(shape.T_WS * local);
  }
  // Two triangles per face; each is then wound counter-clockwise seen from outside.
  static constexpr std::array<std::array<int, 3>, 12> kFaces{{
      {0, 2, 6}, {0, 6, 4},  // -x
      {1, 5, 7}, {1, 7, 3},  // +x
      {0, 4, 5}, {0, 5, 1},  // -y
      {2, 3, 7}, {2, 7, 6},  // +y
      {0, 1, 3}, {0, 3, 2},  // -z
      {4, 6, 7}, {4, 7, 5},  // +z
  }};
  for (const auto& f : kFaces) {
    Eigen::Vector3i tri(base + f[0], base + f[1], base + f[2]);
    const Vec3& a = world.vertices[tri(0)];
    const Vec3& b = world.vertices[tri(1)];
    const Vec3& c = world.vertices[tri(2)];
    const Vec3 outward = (a + b + c) / 3.0 - center_W;
    if ((b - a).cross(c - a).dot(outward) < 0.0) std::swap(tri(1), tri(2));
    world.triangles.push_back(tri);
  }
  world.shapes.push_back(shape);
}

/// Appends a closed room: six walls of `thickness` [m] whose inner faces bound `interior`
/// exactly (axis-aligned). The walls overlap at the edges so the room has no gap.
inline void addClosedRoom(World& world, const Aabb& interior, double thickness,
                          const std::string& name = "room") {
  interior.validate("addClosedRoom interior");
  detail::requirePositive(thickness, "addClosedRoom thickness");
  const Vec3 c = 0.5 * (interior.min + interior.max);
  const Vec3 outer = interior.size().array() + 2.0 * thickness;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      Vec3 size = outer;
      size(axis) = thickness;
      Vec3 center = c;
      center(axis) = side == 0 ? interior.min(axis) - 0.5 * thickness
                               : interior.max(axis) + 0.5 * thickness;
      addBox(world, center, size, 0.0,
             name + "::wall" + std::to_string(2 * axis + side));
    }
  }
}

}  // namespace real::sim
