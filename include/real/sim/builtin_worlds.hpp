#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "real/sim/scenario.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// A world the project defines itself, generated in code (no files), with its scenario.
struct BuiltinWorld {
  World world;
  Scenario scenario;  ///< world = "builtin:<name>", world_seed = the seed it was made from
};

/// Options of the generated maze. The defaults give the paper's small-map scale (Fig. 5a):
/// 24 x 28 m on a 6 x 7 grid of 4 m cells, 0.4 m walls, so corridors are 3.6 m wide between
/// wall faces (a 0.4 m-radius vehicle keeps 1.4 m to either wall on the centre line).
struct MazeOptions {
  int cells_x = 6;              ///< cells along x
  int cells_y = 7;              ///< cells along y
  double cell_size = 4.0;       ///< [m] wall-centre spacing
  double wall_thickness = 0.4;  ///< [m]
  double wall_height = 4.0;     ///< [m] taller than the 3 m volume V: the maze cannot be overflown
  double height = 3.0;          ///< [m] top of the exploration volume V
  double loop_fraction = 0.15;  ///< fraction of the perfect maze's inner walls removed to make loops

  /// Throws real::Error naming the first invalid field and its value.
  void validate() const;
};

/// A seeded maze: a perfect maze (randomised depth-first search over the cells, so every
/// cell is reachable from every other) with `loop_fraction` of the remaining inner walls then
/// removed at random, which opens loops (and so loop-closure opportunities) without ever
/// disconnecting anything. Collinear wall runs are merged into one box each; boxes extend
/// half a thickness past their ends so corners are closed. A ground plane covers the maze
/// with 2 m to spare. Scenario: bounds 0..cells*cell_size x 0..height, start at the centre
/// of cell (0, 0) at 1 m, facing an open side, Table I's small-map settings. The same seed
/// and options give the same world, bit for bit, on every platform (own integer mapping of a
/// std::mt19937_64 stream).
BuiltinWorld builtinMaze(std::uint64_t seed = 1, const MazeOptions& options = {});

/// A 3-D world: a closed corridor 30 x 4 x 4 m (floor, ceiling, walls) crossed by five beams
/// spanning its width, each either low (floor to ~2 m: fly over), high (~2 m to the ceiling:
/// fly under) or in the middle (1.4 to 2.6 m: over or under). The seed orders and jitters
/// them, always with at least one low and one high beam, so no constant flying height gets
/// through: the planner must climb and descend. Scenario: bounds (0, 0, 0)..(30, 4, 4), start
/// at (1.5, 2, 1) facing +x, r_max 6 m.
BuiltinWorld builtinBeams(std::uint64_t seed = 1);

/// The names builtinWorld() accepts: "maze", "beams".
std::vector<std::string> builtinWorldNames();

/// The built-in world `name` made from `seed`. Throws real::Error naming the unknown name and
/// listing the known ones.
BuiltinWorld builtinWorld(const std::string& name, std::uint64_t seed = 1);

}  // namespace real::sim
