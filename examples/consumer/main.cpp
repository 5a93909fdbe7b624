// Built against an installed real package by the install.consumer_project test.
#include <iostream>

#include <real/real.hpp>

int main() {
  // A 3 x 3 x 3 m room at 0.3 m: mark it free and ask the planner-facing interface about it.
  real::GridMap map(real::Aabb{real::Vec3(0, 0, 0), real::Vec3(3, 3, 3)}, 0.3);
  map.fill(real::Occupancy::Free);
  const bool clear = map.isSphereFree(real::Vec3(1.5, 1.5, 1.5), 0.4);

  // The Explorer, from the same umbrella header: built over an 8 x 6 x 3 m volume, nothing seen.
  real::ExplorerOptions options;
  options.bounds = real::Aabb{real::Vec3(0, 0, 0), real::Vec3(8, 6, 3)};
  const real::Explorer explorer(options);
  const bool empty = explorer.trajectory().empty() && explorer.graph().size() == 0;

  std::cout << "real " << real::versionString() << " (headers " << REAL_VERSION_STRING
            << "): sphere in a free room is " << (clear ? "clear" : "blocked")
            << "; a new Explorer has " << (empty ? "no trajectory yet" : "unexpected state") << '\n';
  return clear && empty ? 0 : 1;
}
