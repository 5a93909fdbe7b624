#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "real/core/types.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// Appending shapes to a World: each call triangulates one primitive in the world frame, appends
/// its triangles to World::triangles (wound counter-clockwise seen from outside, i.e. outward
/// normals) and records a Shape that points at them. The SDF loader, the built-in worlds and
/// tests all build worlds this way.
///
/// Curved primitives are tessellated with their vertices on the true surface (an inscribed
/// polygon), so the triangulated surface lies at most r (1 - cos(pi / segments)) inside it
/// (0.5 % of r at 32 segments); Shape keeps the exact primitive for anyone who needs it.
/// Every function throws real::Error naming the shape when a size is not positive or the pose
/// is not finite, and then leaves the world unchanged.

/// A box of edge lengths `size` [m] centred on the shape frame S (8 vertices, 12 triangles).
void addBox(World& world, const std::string& name, const Eigen::Isometry3d& T_WS, const Vec3& size);

/// A cylinder of `radius` and `length` [m] along S's z, centred on S, with closed caps.
void addCylinder(World& world, const std::string& name, const Eigen::Isometry3d& T_WS, double radius,
                 double length, int segments = 32);

/// A sphere of `radius` [m] centred on S (a UV sphere of `segments` meridians, segments / 2 rings).
void addSphere(World& world, const std::string& name, const Eigen::Isometry3d& T_WS, double radius,
               int segments = 32);

/// A plane through S's origin with normal S's z, as a finite rectangle of `size` (x, y) [m]
/// centred on S (2 triangles, facing +z). SDF planes are infinite in Gazebo; a finite
/// rectangle of the size the world gives is what a camera or collision check can see.
void addPlane(World& world, const std::string& name, const Eigen::Isometry3d& T_WS,
              const Eigen::Vector2d& size);

/// A triangle mesh given in S: `vertices_S` [m] and index triples into them (kept as given).
/// Throws real::Error naming the shape when it has no triangles, an index is out of range or a
/// vertex is not finite.
void addMesh(World& world, const std::string& name, const Eigen::Isometry3d& T_WS,
             const std::vector<Vec3>& vertices_S, const std::vector<Eigen::Vector3i>& triangles);

/// Appends a box of edge lengths `size` [m], centred at `center_W` and turned by `yaw` [rad]
/// about +z, to `world` (named "box<index>" when `name` is empty). Meant for hand-built worlds
/// in tests and built-in scenarios; loaded worlds come from the SDF loader.
/// Throws real::Error on a non-finite centre or yaw, or a size that is not > 0 on every axis.
inline void addBox(World& world, const Vec3& center_W, const Vec3& size, double yaw = 0.0,
                   const std::string& name = "") {
  real::detail::requireFinite(center_W, "addBox center_W");
  real::detail::requireFinite(yaw, "addBox yaw");
  for (int i = 0; i < 3; ++i) real::detail::requirePositive(size(i), "addBox size(" + std::to_string(i) + ")");
  Eigen::Isometry3d T_WS = Eigen::Isometry3d::Identity();
  T_WS.translation() = center_W;
  T_WS.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  addBox(world, name.empty() ? "box" + std::to_string(world.shapes.size()) : name, T_WS, size);
}

/// Appends a closed room: six walls of `thickness` [m] whose inner faces bound `interior`
/// exactly (axis-aligned). The walls overlap at the edges so the room has no gap.
inline void addClosedRoom(World& world, const Aabb& interior, double thickness,
                          const std::string& name = "room") {
  interior.validate("addClosedRoom interior");
  real::detail::requirePositive(thickness, "addClosedRoom thickness");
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
