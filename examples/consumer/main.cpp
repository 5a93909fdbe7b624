// Built against an installed real package by the install.consumer_project test.
#include <iostream>

#include <real/real.hpp>

int main() {
  // A 3 x 3 x 3 m room at 0.3 m: mark it free and ask the planner-facing interface about it.
  real::GridMap map(real::Aabb{real::Vec3(0, 0, 0), real::Vec3(3, 3, 3)}, 0.3);
  map.fill(real::Occupancy::Free);
  const bool clear = map.isSphereFree(real::Vec3(1.5, 1.5, 1.5), 0.4);
  std::cout << "real " << real::versionString() << " (headers " << REAL_VERSION_STRING
            << "): sphere in a free room is " << (clear ? "clear" : "blocked") << '\n';
  return clear ? 0 : 1;
}
