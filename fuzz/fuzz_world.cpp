// libFuzzer target: the SDF world loader with its meshes (libsdformat, assimp). An input is a
// world file followed by the files it refers to (fuzz_files.hpp: model.sdf files under models/,
// meshes in any format assimp reads), all written to a fresh folder whose models/ is the model
// path. Properties: only real::Error escapes; a loaded world is consistent (every triangle
// indexes a vertex, every vertex finite, the shapes' triangle ranges tile the soup) and within
// the triangle limit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "fuzz_files.hpp"
#include "real/sim/world_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 65536) return -1;
  using real::fuzz::check;
  const auto files = real::fuzz::splitFiles(std::string(reinterpret_cast<const char*>(data), size), "world.sdf");
  const std::filesystem::path dir = real::fuzz::freshFolder("world");
  std::filesystem::create_directories(dir / "models");
  real::fuzz::writeFiles(dir, files);
  real::sim::SimulationLimits limits;
  limits.max_triangles = 100000;  // keeps each run fast; the limit itself is part of what is fuzzed
  try {
    const real::sim::World world = real::sim::loadWorld((dir / "world.sdf").string(), {(dir / "models").string()}, limits);
    check(world.triangles.size() <= limits.max_triangles, "the world holds more triangles than the limit");
    for (const real::Vec3& v : world.vertices) check(v.allFinite(), "a world vertex is not finite");
    for (const Eigen::Vector3i& t : world.triangles) {
      for (int k = 0; k < 3; ++k) {
        check(t(k) >= 0 && static_cast<std::size_t>(t(k)) < world.vertices.size(), "a triangle indexes no vertex");
      }
    }
    std::size_t next = 0;
    for (const real::sim::Shape& s : world.shapes) {
      check(s.first_triangle == next, "shape triangle ranges do not tile the soup");
      next += s.triangle_count;
    }
    check(next == world.triangles.size(), "shape triangle ranges do not cover the soup");
  } catch (const real::Error&) {
  }
  return 0;
}
