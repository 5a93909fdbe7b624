// Prints what the library is and checks one true fact about it: a ball in a free room is
// clear, and the same ball against a wall is not.
#include <iostream>

#include <real/real.hpp>

int main() {
  using real::Vec3;
  real::GridMap map(real::Aabb{Vec3(0, 0, 0), Vec3(6, 6, 3)}, 0.3);
  map.fill(real::Occupancy::Free);
  map.setBox(real::Aabb{Vec3(3.0, 0, 0), Vec3(3.3, 6, 3)}, real::Occupancy::Occupied);
  const bool open = map.isSphereFree(Vec3(1.5, 3.0, 1.5), 0.4);
  const bool wall = map.isSphereFree(Vec3(2.8, 3.0, 1.5), 0.4);
  std::cout << "real " << real::versionString() << '\n'
            << "  map: " << map.dims().transpose() << " voxels of " << map.resolution() << " m\n"
            << "  ball r=0.4 m in the open: " << (open ? "clear" : "blocked") << '\n'
            << "  ball r=0.4 m 0.2 m from a wall: " << (wall ? "clear" : "blocked") << '\n';
  return (open && !wall) ? 0 : 1;
}
