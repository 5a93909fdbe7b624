// libFuzzer target: OccupancyMap integration. The input chooses the map (resolution, V, range,
// insertion mode) and a camera, then a sequence of depth frames at arbitrary (sometimes
// non-rigid) poses with arbitrary depths (NaN, inf, negative, 1e38), point clouds with
// arbitrary points and origins, and take-off balls. Properties: only real::Error escapes and
// leaves the map unchanged; after every call the map's bookkeeping agrees with its voxels
// (knownCount, the touched / changed lists inside V, changed within touched); a saved map loads
// back to the same states.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include "fuzz_bytes.hpp"
#include "fuzz_common.hpp"
#include "fuzz_explorer_input.hpp"
#include "real/map/occupancy_map.hpp"

namespace {

using real::Vec3;
using real::VoxelIndex;
using real::fuzz::ByteReader;
using real::fuzz::check;

std::size_t knownInState(const real::OccupancyMap& map) {
  const auto& states = map.denseStates();
  return static_cast<std::size_t>(std::count_if(states.begin(), states.end(), [](std::uint8_t s) {
    return s != static_cast<std::uint8_t>(real::Occupancy::Unknown);
  }));
}

void checkResult(const real::OccupancyMap& map, const real::InsertResult& r) {
  check(map.knownCount() == knownInState(map), "knownCount() disagrees with the dense states");
  check(r.touched_hit.size() == r.touched.size(), "touched_hit and touched differ in size");
  std::set<std::tuple<int, int, int>> touched;
  for (const VoxelIndex& v : r.touched) {
    check(map.grid().contains(v), "a touched voxel lies outside V");
    check(touched.emplace(v.x(), v.y(), v.z()).second, "a voxel is listed twice in touched");
  }
  for (const VoxelIndex& v : r.changed) {
    check(touched.count({v.x(), v.y(), v.z()}) == 1, "a changed voxel is not among the touched ones");
  }
  check(r.hits + r.truncated + r.no_return + r.non_finite <= r.points, "more returns counted than points offered");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 65536) return -1;
  ByteReader in(data, size);
  real::OccupancyMapOptions o;
  o.resolution = in.range(0.1, 0.6);
  const double x0 = in.range(-5.0, 5.0);
  const double y0 = in.range(-5.0, 5.0);
  const Vec3 lo(x0, y0, in.range(-2.0, 2.0));
  const double sx = in.range(0.5, 10.0);
  const double sy = in.range(0.5, 10.0);
  o.bounds = real::Aabb{lo, lo + Vec3(sx, sy, in.range(0.5, 4.0))};
  o.max_range = in.range(0.5, 10.0);
  const std::uint8_t flags = in.u8();
  o.insertion = (flags & 1) ? real::InsertionMode::Exact : real::InsertionMode::Downsampled;
  o.clear_no_return = flags & 2;
  const int width = 1 + in.pick(32);
  const int height = 1 + in.pick(24);
  const double h_fov = in.range(0.2, 2.8);
  const real::PinholeCamera camera = real::PinholeCamera::fromFov(h_fov, in.range(0.2, 2.8), width, height, in.range(0.5, 12.0));
  std::optional<real::OccupancyMap> map;
  try {
    map.emplace(o);
  } catch (const real::Error&) {
    return 0;  // bounds that hold no voxel centre
  }
  for (int op = 0; op < 32 && !in.empty(); ++op) {
    const std::vector<std::uint8_t> before = map->denseStates();
    try {
      switch (in.pick(3)) {
        case 0: {
          const real::DepthImage image = real::fuzz::garbageImage(in, camera);
          checkResult(*map, map->insertDepthImage(image, camera, real::fuzz::arbitraryPose(in)));
          break;
        }
        case 1: {
          const Vec3 origin = real::fuzz::arbitraryPoint(in);
          checkResult(*map, map->insertPointCloud(real::fuzz::arbitraryCloud(in), origin));
          break;
        }
        default: {
          const Vec3 centre = real::fuzz::arbitraryPoint(in);
          checkResult(*map, map->setFreeSphere(centre, real::fuzz::hostile(in, 0.0, 3.0)));
          break;
        }
      }
    } catch (const real::Error&) {
      check(map->denseStates() == before, "a refused call changed the map");
    }
  }
  if (flags & 4) {  // save and load back: the same states
    static const std::string file =
        (std::filesystem::temp_directory_path() / ("real_fuzz_integrate_" + std::to_string(getpid()) + ".bt")).string();
    map->save(file);
    real::OccupancyMap loaded(o);
    loaded.load(file);
    check(loaded.denseStates() == map->denseStates(), "a saved map loads back with other states");
  }
  return 0;
}
