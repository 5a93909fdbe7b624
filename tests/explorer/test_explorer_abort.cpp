#include <catch2/catch.hpp>

#include <real/explorer.hpp>

#include "toy_host.hpp"

using real::ExplorerMode;
using real::Trigger;
using real::Vec3;
using real::test::Box;
using real::test::ToyHost;
using real::test::ToyWorld;

// III.F: a global flight stops as soon as new frontier appears in the field of view. A long
// corridor explored from off-centre: after the near dead end the vehicle flies back (global)
// through known space towards the far end, whose unknown part comes into the camera's range
// while the flight is still under way.
TEST_CASE("New frontier in view during a global flight aborts it back to local", "[explorer]") {
  const ToyWorld world{real::Aabb{Vec3(0, 0, 0), Vec3(34, 3, 3)}, {}};
  real::Explorer explorer(real::test::toyOptions(world.room));
  ToyHost host{world, explorer};
  host.run(real::test::restAt(Vec3(9, 1.5, 1.5)), 400.0);
  int aborts = 0;
  for (std::size_t k = 1; k < host.plans.size(); ++k) {
    const auto& before = host.plans[k - 1].result;
    const auto& now = host.plans[k].result;
    UNSCOPED_INFO("t " << host.plans[k].t << " mode " << real::toString(now.mode) << " trigger " << real::toString(now.trigger));
    if (before.mode == ExplorerMode::Global && now.trigger == Trigger::NewFrontier) {
      ++aborts;
      CHECK(now.mode == ExplorerMode::Local);
    }
  }
  CHECK(aborts >= 1);
  CHECK(host.min_clearance >= explorer.options().vehicle_radius - 1e-6);
}
