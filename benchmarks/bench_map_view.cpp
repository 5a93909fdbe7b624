// Reference clearance query of the in-memory grid: the brute-force baseline that faster
// backends are measured against.
#include <benchmark/benchmark.h>

#include <real/map/grid_map.hpp>

namespace {

void BM_GridMapSphereQueryReference(benchmark::State& state) {
  real::GridMap map(real::Aabb{real::Vec3(0, 0, 0), real::Vec3(24, 28, 3)}, 0.3);
  map.fill(real::Occupancy::Free);
  const real::Vec3 c(12.1, 14.2, 1.5);
  for (auto _ : state) {
    benchmark::DoNotOptimize(map.isSphereFree(c, 0.4));
  }
}
BENCHMARK(BM_GridMapSphereQueryReference);

}  // namespace
