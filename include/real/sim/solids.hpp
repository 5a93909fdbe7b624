#pragma once

#include "real/core/types.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// The shape of `world` whose solid interior holds the point p_W [m], or nullptr when none does.
///
/// The simulator's world is surfaces (a triangle soup), so a distance test sees only how far a
/// point is from the nearest surface: the centre of a thick block is far from every face and
/// looks like free space. This asks the ground-truth geometry instead:
///  - Box, Cylinder, Sphere: the exact primitive (World::shapes), strictly inside (a point on
///    the surface is not inside);
///  - Mesh: only a closed mesh has an inside (every edge shared by an even number of its
///    triangles, vertices matched by position to 1 µm); the point is inside when rays from it
///    cross the mesh an odd number of times (the majority of three fixed, non-axis directions,
///    so a ray grazing an edge cannot decide alone). An open mesh (a terrain, a single wall
///    sheet) has no inside and is never reported;
///  - Plane: no inside.
/// The first shape found, in World::shapes order.
const Shape* solidContaining(const World& world, const Vec3& p_W);

}  // namespace real::sim
