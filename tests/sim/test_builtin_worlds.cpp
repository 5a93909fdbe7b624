#include <catch2/catch.hpp>

#include <cmath>

#include <real/sim/builtin_worlds.hpp>

#include "free_space.hpp"

using real::Aabb;
using real::Vec3;
using real::sim::test::clearance;
using real::sim::test::FreeSpaceSearch;

namespace {

constexpr double kRadius = 0.4;  // [m] the vehicle radius the built-in worlds are made for

/// Whether a sphere of kRadius moves freely along the straight segment a -> b (sampled every
/// 2 cm: a wall is 40 cm thick, so no sample pattern can step over one).
bool segmentFree(const real::sim::World& world, const Vec3& a, const Vec3& b) {
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.02));
  for (int i = 0; i <= n; ++i) {
    if (clearance(world, a + (b - a) * (static_cast<double>(i) / n)) <= kRadius) return false;
  }
  return true;
}

/// Open passages between 4-adjacent maze cells, judged geometrically at 1.5 m height.
int openPassages(const real::sim::World& world, const real::sim::MazeOptions& o) {
  auto centre = [&](int i, int j) { return Vec3((i + 0.5) * o.cell_size, (j + 0.5) * o.cell_size, 1.5); };
  int open = 0;
  for (int i = 0; i < o.cells_x; ++i) {
    for (int j = 0; j < o.cells_y; ++j) {
      if (i + 1 < o.cells_x) open += segmentFree(world, centre(i, j), centre(i + 1, j));
      if (j + 1 < o.cells_y) open += segmentFree(world, centre(i, j), centre(i, j + 1));
    }
  }
  return open;
}

}  // namespace

TEST_CASE("Built-in maze is connected, has loops, wide corridors and a free start", "[sim][builtin]") {
  const real::sim::MazeOptions o;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const real::sim::BuiltinWorld maze = real::sim::builtinMaze(seed);
    const real::sim::Scenario& sc = maze.scenario;
    CHECK(sc.world == "builtin:maze");
    CHECK(sc.world_seed == seed);
    CHECK((sc.bounds.max - Vec3(24, 28, 3)).norm() == 0.0);
    CHECK(clearance(maze.world, sc.start_p_W) > kRadius);
    // The start heading looks down an open corridor: a sphere flies 4 m (one cell) that way.
    CHECK(segmentFree(maze.world, sc.start_p_W, sc.start_p_W + 4.0 * Vec3(std::cos(sc.start_yaw), std::sin(sc.start_yaw), 0)));

    // Every cell centre is reachable from the start by a sphere of the vehicle radius
    // (brute-force search over 0.1 m steps of the plane z = 1.5).
    const FreeSpaceSearch search(maze.world, Aabb{Vec3(0, 0, 1.45), Vec3(24, 28, 1.55)}, 0.1, kRadius,
                                 Vec3(sc.start_p_W.x(), sc.start_p_W.y(), 1.5));
    for (int i = 0; i < o.cells_x; ++i) {
      for (int j = 0; j < o.cells_y; ++j) {
        const Vec3 c((i + 0.5) * o.cell_size, (j + 0.5) * o.cell_size, 1.5);
        INFO("seed " << seed << " cell " << i << ", " << j);
        CHECK(search.reachedAt(c));
        // Corridors are cell - thickness = 3.6 m wide: each centre is 1.8 m from every wall.
        double wall = std::numeric_limits<double>::infinity();
        for (const auto& s : maze.world.shapes) {
          if (s.kind == real::sim::Shape::Kind::Box) wall = std::min(wall, real::sim::test::distanceToShape(s, c));
        }
        CHECK(wall >= 1.8 - 1e-9);
      }
    }
    // A spanning tree of 42 cells has 41 passages; the removed walls add loops.
    CHECK(openPassages(maze.world, o) > o.cells_x * o.cells_y - 1);

    // Walls stand on the maze's footprint (half a thickness beyond its border), up to 4 m.
    Aabb walls{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
    for (const auto& s : maze.world.shapes) {
      if (s.kind == real::sim::Shape::Kind::Plane) continue;  // the ground, 2 m beyond the maze
      for (std::size_t t = s.first_triangle; t < s.first_triangle + s.triangle_count; ++t) {
        for (int k = 0; k < 3; ++k) {
          walls.min = walls.min.cwiseMin(maze.world.vertices[maze.world.triangles[t](k)]);
          walls.max = walls.max.cwiseMax(maze.world.vertices[maze.world.triangles[t](k)]);
        }
      }
    }
    CHECK((walls.min - Vec3(-0.2, -0.2, 0)).norm() < 1e-12);
    CHECK((walls.max - Vec3(24.2, 28.2, 4)).norm() < 1e-12);
  }
}

TEST_CASE("Built-in maze without loops is a perfect maze (a spanning tree)", "[sim][builtin]") {
  real::sim::MazeOptions o;
  o.loop_fraction = 0.0;
  for (std::uint64_t seed : {4u, 5u}) {
    const real::sim::BuiltinWorld maze = real::sim::builtinMaze(seed, o);
    // Connected (previous test's search) and exactly cells - 1 passages: no loop, no wall missing.
    const FreeSpaceSearch search(maze.world, Aabb{Vec3(0, 0, 1.45), Vec3(24, 28, 1.55)}, 0.1, kRadius, Vec3(2, 2, 1.5));
    for (int i = 0; i < o.cells_x; ++i)
      for (int j = 0; j < o.cells_y; ++j) CHECK(search.reachedAt(Vec3((i + 0.5) * 4, (j + 0.5) * 4, 1.5)));
    CHECK(openPassages(maze.world, o) == o.cells_x * o.cells_y - 1);
  }
}

TEST_CASE("Built-in maze is deterministic per seed", "[sim][builtin]") {
  const real::sim::World a = real::sim::builtinMaze(11).world;
  const real::sim::World b = real::sim::builtinMaze(11).world;
  const real::sim::World c = real::sim::builtinMaze(12).world;
  CHECK(a.vertices == b.vertices);
  CHECK(a.triangles == b.triangles);
  CHECK(a.vertices != c.vertices);
}

TEST_CASE("Built-in beams world needs flying over and under", "[sim][builtin]") {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const real::sim::BuiltinWorld beams = real::sim::builtinBeams(seed);
    const real::sim::Scenario& sc = beams.scenario;
    INFO("seed " << seed);
    CHECK(clearance(beams.world, sc.start_p_W) > kRadius);
    // No constant height gets through: at every z the straight flight along the corridor axis
    // is blocked somewhere (z every 5 cm, well below the beams' 60 cm thickness and ~2 m splits).
    for (double z = kRadius + 0.05; z < sc.bounds.max.z() - kRadius; z += 0.05) {
      CHECK_FALSE(segmentFree(beams.world, Vec3(1.5, 2.0, z), Vec3(28.5, 2.0, z)));
    }
    // Yet the far end is reachable in 3-D (brute-force search in 0.1 m steps over V).
    const FreeSpaceSearch search(beams.world, sc.bounds, 0.1, kRadius, sc.start_p_W);
    bool far_end = false;
    for (double z = 0.45; z < 3.6; z += 0.1) far_end |= search.reachedAt(Vec3(28.5, 2.0, z));
    CHECK(far_end);
  }
  CHECK(real::sim::builtinBeams(1).world.vertices == real::sim::builtinBeams(1).world.vertices);
  CHECK(real::sim::builtinBeams(1).world.vertices != real::sim::builtinBeams(2).world.vertices);
}

TEST_CASE("builtinWorld looks names up and rejects unknown ones and bad options", "[sim][builtin]") {
  CHECK(real::sim::builtinWorldNames() == std::vector<std::string>{"maze", "beams"});
  for (const std::string& name : real::sim::builtinWorldNames()) {
    CHECK(real::sim::builtinWorld(name, 3).scenario.world == "builtin:" + name);
  }
  CHECK(real::sim::builtinWorld("maze", 3).world.vertices == real::sim::builtinMaze(3).world.vertices);
  REQUIRE_THROWS_WITH(real::sim::builtinWorld("castle"), "builtinWorld: unknown world 'castle' (known: maze, beams)");
  real::sim::MazeOptions o;
  o.loop_fraction = 1.5;
  REQUIRE_THROWS_WITH(real::sim::builtinMaze(1, o), "MazeOptions.loop_fraction must be in [0, 1], got 1.5");
  o = real::sim::MazeOptions{};
  o.cell_size = 0.3;
  REQUIRE_THROWS_WITH(real::sim::builtinMaze(1, o), Catch::StartsWith("MazeOptions.cell_size - wall_thickness (corridor width) must be > 0"));
}
