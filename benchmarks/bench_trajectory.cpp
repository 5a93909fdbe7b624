// Trajectory core: building and placing the Peacock bank (section III.D), refinement (III.H).
#include <benchmark/benchmark.h>

#include <real/trajectory/peacock_bank.hpp>

namespace {

// The default bank from scratch: 35 first and 175 second steps, solved and sampled.
void BM_PeacockBankBuild(benchmark::State& state) {
  const real::PeacockOptions options;
  for (auto _ : state) {
    real::PeacockBank bank(options);
    benchmark::DoNotOptimize(bank.maxGap());
  }
}
BENCHMARK(BM_PeacockBankBuild);

// Placing the default bank at a pose (rigid transform of first steps and their samples).
void BM_PeacockBankPlace(benchmark::State& state) {
  const real::PeacockBank bank;
  const real::Vec3 p(3.0, -2.0, 1.5);
  double yaw = 0.3;
  for (auto _ : state) {
    real::PlacedPeacockBank placed = bank.place(p, yaw);
    benchmark::DoNotOptimize(placed.endPoint_W(2, 3));
    yaw += 1e-3;
  }
}
BENCHMARK(BM_PeacockBankPlace);

}  // namespace
