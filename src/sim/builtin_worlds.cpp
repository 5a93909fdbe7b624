// Worlds generated in code: a seeded maze at the paper's small-map scale and a 3-D beam corridor.
#include "real/sim/builtin_worlds.hpp"

#include <cmath>
#include <random>
#include <utility>

#include "real/core/error.hpp"
#include "real/sim/world_builder.hpp"

namespace real::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Uniform integer in [0, n) from the raw 64-bit stream (std::uniform_int_distribution is
/// implementation-defined; this mapping is the same everywhere). The modulo bias, < n / 2^64,
/// is irrelevant here.
std::size_t pick(std::mt19937_64& rng, std::size_t n) { return static_cast<std::size_t>(rng() % n); }

/// Uniform double in [0, 1) from the top 53 bits.
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

template <typename T>
void shuffle(std::vector<T>& v, std::mt19937_64& rng) {
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[pick(rng, i)]);
}

/// Wall presence on the maze grid. vertical(i, j): the wall on the line x = i * cell between
/// cells (i - 1, j) and (i, j), i in 0..nx; horizontal(i, j): on y = j * cell between
/// (i, j - 1) and (i, j), j in 0..ny.
struct MazeWalls {
  int nx, ny;
  std::vector<char> vertical, horizontal;
  MazeWalls(int nx_, int ny_)
      : nx(nx_), ny(ny_), vertical(static_cast<std::size_t>((nx_ + 1) * ny_), 1),
        horizontal(static_cast<std::size_t>(nx_ * (ny_ + 1)), 1) {}
  char& v(int i, int j) { return vertical[static_cast<std::size_t>(i * ny + j)]; }
  char& h(int i, int j) { return horizontal[static_cast<std::size_t>(j * nx + i)]; }
};

/// Randomised depth-first search from cell (0, 0): a spanning tree of the cell grid.
void carvePerfectMaze(MazeWalls& walls, std::mt19937_64& rng) {
  const int nx = walls.nx, ny = walls.ny;
  std::vector<char> visited(static_cast<std::size_t>(nx * ny), 0);
  std::vector<std::pair<int, int>> stack{{0, 0}};
  visited[0] = 1;
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    std::vector<std::pair<int, int>> next;  // unvisited neighbours, in a fixed order
    if (i + 1 < nx && !visited[(i + 1) * ny + j]) next.emplace_back(i + 1, j);
    if (i > 0 && !visited[(i - 1) * ny + j]) next.emplace_back(i - 1, j);
    if (j + 1 < ny && !visited[i * ny + j + 1]) next.emplace_back(i, j + 1);
    if (j > 0 && !visited[i * ny + j - 1]) next.emplace_back(i, j - 1);
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const auto [a, b] = next[pick(rng, next.size())];
    if (a != i) walls.v(std::max(a, i), j) = 0;
    else walls.h(i, std::max(b, j)) = 0;
    visited[a * ny + b] = 1;
    stack.emplace_back(a, b);
  }
}

/// Removes `fraction` of the inner walls still standing (each removal adds a loop).
void openLoops(MazeWalls& walls, double fraction, std::mt19937_64& rng) {
  std::vector<char*> inner;
  for (int i = 1; i < walls.nx; ++i) {
    for (int j = 0; j < walls.ny; ++j) {
      if (walls.v(i, j)) inner.push_back(&walls.v(i, j));
    }
  }
  for (int j = 1; j < walls.ny; ++j) {
    for (int i = 0; i < walls.nx; ++i) {
      if (walls.h(i, j)) inner.push_back(&walls.h(i, j));
    }
  }
  shuffle(inner, rng);
  const auto remove = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(inner.size())));
  for (std::size_t k = 0; k < remove && k < inner.size(); ++k) *inner[k] = 0;
}

Scenario smallMapScenario(const std::string& name, std::uint64_t seed) {
  Scenario s;  // Table I small-map settings are Scenario's defaults
  s.name = "builtin:" + name;
  s.world = s.name;
  s.world_seed = seed;
  return s;
}

}  // namespace

void MazeOptions::validate() const {
  real::detail::require(cells_x >= 1 && cells_x <= 200, "MazeOptions.cells_x must be in 1..200, got " + std::to_string(cells_x));
  real::detail::require(cells_y >= 1 && cells_y <= 200, "MazeOptions.cells_y must be in 1..200, got " + std::to_string(cells_y));
  real::detail::requirePositive(wall_thickness, "MazeOptions.wall_thickness");
  real::detail::requirePositive(cell_size - wall_thickness, "MazeOptions.cell_size - wall_thickness (corridor width)");
  real::detail::requirePositive(wall_height, "MazeOptions.wall_height");
  real::detail::requirePositive(height, "MazeOptions.height");
  real::detail::require(loop_fraction >= 0.0 && loop_fraction <= 1.0,
                  "MazeOptions.loop_fraction must be in [0, 1], got " + real::detail::toString(loop_fraction));
}

BuiltinWorld builtinMaze(std::uint64_t seed, const MazeOptions& o) {
  o.validate();
  std::mt19937_64 rng(seed);
  MazeWalls walls(o.cells_x, o.cells_y);
  carvePerfectMaze(walls, rng);
  openLoops(walls, o.loop_fraction, rng);

  BuiltinWorld out;
  out.world.name = "builtin:maze";
  const double c = o.cell_size, t = o.wall_thickness, zc = 0.5 * o.wall_height;
  const double width = o.cells_x * c, length = o.cells_y * c;
  addPlane(out.world, "ground", Eigen::Isometry3d(Eigen::Translation3d(0.5 * width, 0.5 * length, 0.0)),
           Eigen::Vector2d(width + 4.0, length + 4.0));
  // Each maximal run of consecutive walls on a grid line becomes one box.
  for (int i = 0; i <= o.cells_x; ++i) {
    for (int j0 = 0; j0 < o.cells_y;) {
      if (!walls.v(i, j0)) { ++j0; continue; }
      int j1 = j0;
      while (j1 < o.cells_y && walls.v(i, j1)) ++j1;
      addBox(out.world, Vec3(i * c, 0.5 * (j0 + j1) * c, zc), Vec3(t, (j1 - j0) * c + t, o.wall_height), 0.0,
             "wall_x" + std::to_string(i) + "_y" + std::to_string(j0) + "-" + std::to_string(j1));
      j0 = j1;
    }
  }
  for (int j = 0; j <= o.cells_y; ++j) {
    for (int i0 = 0; i0 < o.cells_x;) {
      if (!walls.h(i0, j)) { ++i0; continue; }
      int i1 = i0;
      while (i1 < o.cells_x && walls.h(i1, j)) ++i1;
      addBox(out.world, Vec3(0.5 * (i0 + i1) * c, j * c, zc), Vec3((i1 - i0) * c + t, t, o.wall_height), 0.0,
             "wall_y" + std::to_string(j) + "_x" + std::to_string(i0) + "-" + std::to_string(i1));
      i0 = i1;
    }
  }

  out.scenario = smallMapScenario("maze", seed);
  out.scenario.bounds = Aabb{Vec3(0.0, 0.0, 0.0), Vec3(width, length, o.height)};
  out.scenario.start_p_W = Vec3(0.5 * c, 0.5 * c, std::min(1.0, 0.5 * o.height));
  const bool open_east = o.cells_x > 1 && !walls.v(1, 0);
  out.scenario.start_yaw = open_east ? 0.0 : 0.5 * kPi;  // cell (0, 0) opens east or north
  out.scenario.validate();
  return out;
}

BuiltinWorld builtinBeams(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  constexpr double kLength = 30.0, kWidth = 4.0, kHeight = 4.0, kWall = 0.4, kBeam = 0.6;
  BuiltinWorld out;
  out.world.name = "builtin:beams";
  World& w = out.world;
  const Vec3 mid(0.5 * kLength, 0.5 * kWidth, 0.5 * kHeight);
  const double outer_x = kLength + 2 * kWall, outer_y = kWidth + 2 * kWall, outer_z = kHeight + 2 * kWall;
  addBox(w, Vec3(mid.x(), mid.y(), -0.5 * kWall), Vec3(outer_x, outer_y, kWall), 0.0, "floor");
  addBox(w, Vec3(mid.x(), mid.y(), kHeight + 0.5 * kWall), Vec3(outer_x, outer_y, kWall), 0.0, "ceiling");
  addBox(w, Vec3(mid.x(), -0.5 * kWall, mid.z()), Vec3(outer_x, kWall, outer_z), 0.0, "wall_south");
  addBox(w, Vec3(mid.x(), kWidth + 0.5 * kWall, mid.z()), Vec3(outer_x, kWall, outer_z), 0.0, "wall_north");
  addBox(w, Vec3(-0.5 * kWall, mid.y(), mid.z()), Vec3(kWall, outer_y, outer_z), 0.0, "wall_west");
  addBox(w, Vec3(kLength + 0.5 * kWall, mid.y(), mid.z()), Vec3(kWall, outer_y, outer_z), 0.0, "wall_east");

  enum class Beam { Low, High, Middle };
  std::vector<Beam> beams{Beam::Low, Beam::High, Beam::Middle, Beam::Low, Beam::High};
  shuffle(beams, rng);
  for (std::size_t k = 0; k < beams.size(); ++k) {
    const double x = 5.0 * static_cast<double>(k + 1);
    const double split = 1.8 + 0.4 * unit(rng);  // [m] top of a low beam / bottom of a high one
    double z0 = 1.4, z1 = 2.6;                   // Middle: 1.4 m gaps above and below
    if (beams[k] == Beam::Low) z0 = -kWall, z1 = split;
    if (beams[k] == Beam::High) z0 = split, z1 = kHeight + kWall;
    const char* kind = beams[k] == Beam::Low ? "low" : beams[k] == Beam::High ? "high" : "middle";
    addBox(w, Vec3(x, mid.y(), 0.5 * (z0 + z1)), Vec3(kBeam, outer_y, z1 - z0), 0.0,
           "beam" + std::to_string(k) + "_" + kind);
  }

  out.scenario = smallMapScenario("beams", seed);
  out.scenario.bounds = Aabb{Vec3(0.0, 0.0, 0.0), Vec3(kLength, kWidth, kHeight)};
  out.scenario.start_p_W = Vec3(1.5, 0.5 * kWidth, 1.0);
  out.scenario.start_yaw = 0.0;
  out.scenario.v_max = {0.75, 1.5};
  out.scenario.validate();
  return out;
}

std::vector<std::string> builtinWorldNames() { return {"maze", "beams"}; }

BuiltinWorld builtinWorld(const std::string& name, std::uint64_t seed) {
  if (name == "maze") return builtinMaze(seed);
  if (name == "beams") return builtinBeams(seed);
  std::string known;
  for (const std::string& n : builtinWorldNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error("builtinWorld: unknown world '" + name + "' (known: " + known + ")");
}

}  // namespace real::sim
