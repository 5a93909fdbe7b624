#pragma once
// Test helper: the 2 x 2-cell built-in maze (8 x 8 x 3 m, seed 3) the whole-loop simulation
// tests fly: a few corridors, a turn and loops round its walls, small enough that a couple of
// simulated minutes take a few seconds of CPU. Built once per test executable.

#include "real/sim/builtin_worlds.hpp"

namespace real::test {

inline const sim::BuiltinWorld& smallMaze() {
  static const sim::BuiltinWorld maze = [] {
    sim::MazeOptions o;
    o.cells_x = 2;
    o.cells_y = 2;
    return sim::builtinMaze(3, o);
  }();
  return maze;
}

}  // namespace real::test
