#pragma once

#include <string>
#include <vector>

#include "real/sim/limits.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// Loads the collision geometry of a Gazebo SDF world (libsdformat 12) into a World.
///
/// - `model://NAME/...` URIs (world includes, includes nested inside included models, mesh
///   files) are resolved through `model_paths`, searched in order: each folder holds model
///   folders, the role of GAZEBO_MODEL_PATH. Plain relative mesh paths are resolved against
///   the SDF file that names them.
/// - Poses are composed level by level, world -> model -> nested model ... -> link ->
///   collision, each level resolved in its parent's frame (SDF `relative_to` is honoured).
/// - Collision geometry only: box, cylinder, sphere, plane (a finite rectangle of its
///   `<size>`), and meshes (Collada, STL, OBJ, anything assimp reads) with `<scale>`. Mesh
///   vertices are used as the file stores them, composed with the file's node transforms and
///   unit, but NOT rotated for a Collada `<up_axis>` (Gazebo ignores it too; see
///   ../shared/worlds/README.md).
/// - Visuals, lights, actors and plugins are ignored; lights, actors, plugins and links that
///   have visuals but no collision are listed in World::warnings, by scoped name.
///
/// Shape names are scoped like SDF's: "model::nested::link::collision".
///
/// Throws real::Error naming the file and the element when the world file is missing or
/// malformed, a model folder does not exist, an include cannot be resolved, a mesh cannot be
/// found or read, a collision has a geometry this loader does not support (capsule,
/// ellipsoid, heightmap, polyline, empty), or the world would hold more than
/// limits.max_triangles triangles. That last check comes before the memory is spent: a binary
/// STL's count is read from its header before it is loaded, any other mesh's faces are counted
/// before assimp post-processes them and before they are copied into the world. Thread-safe: loads are serialised because
/// libsdformat resolves nested includes through a process-wide callback, which is installed
/// only for the duration of a load and then restored.
World loadWorld(const std::string& path, const std::vector<std::string>& model_paths = {},
                const SimulationLimits& limits = {});

}  // namespace real::sim
