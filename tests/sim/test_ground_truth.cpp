#include <catch2/catch.hpp>

#include <random>

#include "real/map/grid_map.hpp"
#include "real/sim/detail/triangle_box.hpp"
#include "real/sim/ground_truth.hpp"
#include "real/sim/world_builder.hpp"

using real::Aabb;
using real::GridMap;
using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;
using real::sim::detail::TriangleBoxOverlap;
using real::sim::GroundTruth;
using real::sim::GroundTruthOptions;
using real::sim::VoxelTruth;
using real::sim::World;

namespace {

// Reference for triangle / closed box overlap: clip the triangle polygon against the six
// faces of the box (Sutherland–Hodgman); it overlaps iff something is left.
bool clippedNonEmpty(std::vector<Vec3> poly, const Vec3& lo, const Vec3& hi) {
  for (int axis = 0; axis < 3 && !poly.empty(); ++axis) {
    for (int side = 0; side < 2 && !poly.empty(); ++side) {
      const auto inside = [&](const Vec3& p) { return side == 0 ? p(axis) >= lo(axis) : p(axis) <= hi(axis); };
      const double bound = side == 0 ? lo(axis) : hi(axis);
      std::vector<Vec3> out;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec3& p = poly[i];
        const Vec3& q = poly[(i + 1) % poly.size()];
        if (inside(p)) out.push_back(p);
        if (inside(p) != inside(q)) out.push_back(p + (q - p) * ((bound - p(axis)) / (q(axis) - p(axis))));
      }
      poly = out;
    }
  }
  return !poly.empty();
}

GroundTruthOptions quarterMetre() {
  GroundTruthOptions o;
  o.resolution = 0.25;  // binary-exact, so faces at multiples of 0.25 lie exactly on voxel faces
  o.clearance = 0.25;   // the ball touches the 3 x 3 x 3 voxels around its centre
  return o;
}

// A closed room and V = the room with its walls.
World room(const Aabb& interior, double wall) {
  World w;
  real::sim::addClosedRoom(w, interior, wall);
  return w;
}
Aabb grown(const Aabb& box, double by) { return Aabb{box.min.array() - by, box.max.array() + by}; }

}  // namespace

TEST_CASE("Triangle-box overlap agrees with polygon clipping", "[sim][ground_truth]") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const Vec3 center(0.1, -0.2, 0.3), half(0.5, 0.7, 0.4);
  int overlaps = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const bool expected = clippedNonEmpty({a, b, c}, center - half, center + half);
    const auto got = real::sim::detail::triangleBoxOverlap(a, b, c, center, half);
    overlaps += expected;
    // Random continuous triangles touch the box with probability 0, so Touch never appears and
    // clipping (exact up to a rounding on grazing cuts) is an exact reference.
    REQUIRE(got != TriangleBoxOverlap::Touch);
    REQUIRE((got == TriangleBoxOverlap::Interior) == expected);
  }
  CHECK(overlaps > 2000);  // both outcomes were exercised
  CHECK(overlaps < 18000);
  // A triangle lying in the top face's plane touches; a hair lower it enters, higher it misses
  // (binary-exact box so that the top face is exactly z = 0.75).
  const Vec3 c2(0.25, -0.5, 0.5), h2(0.5, 0.75, 0.25);
  const double top = 0.75;
  const auto flat = [&](double z) {
    return real::sim::detail::triangleBoxOverlap(Vec3(-1, -1, z), Vec3(1, -1, z), Vec3(0, 1, z), c2, h2);
  };
  CHECK(flat(top) == TriangleBoxOverlap::Touch);
  CHECK(flat(top - 1e-12) == TriangleBoxOverlap::Interior);
  CHECK(flat(top + 1e-12) == TriangleBoxOverlap::None);
  // Touching the box along an edge only (triangle in the plane x + y = const through an edge).
  const Vec3 e = c2 + Vec3(h2.x(), h2.y(), 0.0);
  CHECK(real::sim::detail::triangleBoxOverlap(e + Vec3(1, -1, -2), e + Vec3(-1, 1, -2), e + Vec3(0, 0, 2), c2, h2) ==
        TriangleBoxOverlap::Touch);
}

TEST_CASE("Explorable volume of a closed empty room is its analytic interior", "[sim][ground_truth]") {
  SECTION("walls on voxel faces") {
    const Aabb interior{Vec3(0, 0, 0), Vec3(6, 4, 3)};
    const GroundTruth gt(room(interior, 0.5), grown(interior, 0.5), Vec3(3, 2, 1.5), quarterMetre());
    REQUIRE(gt.status() == real::sim::GroundTruthStatus::Ok);
    // The interior is 24 x 16 x 12 voxels of 1/64 m^3: its free core plus the voxels touching
    // the walls (Boundary), corners included.
    CHECK(gt.explorableVolume() == 72.0);  // exact: integer counts times 0.25^3
    CHECK(gt.explorableFree().size() == 22u * 14u * 10u);
    CHECK(gt.explorableCount() == 24u * 16u * 12u);
    CHECK(gt.truth(VoxelIndex(0, 5, 5)) == VoxelTruth::Boundary);
    CHECK(gt.truth(VoxelIndex(1, 5, 5)) == VoxelTruth::Free);
  }
  SECTION("walls inside voxels") {
    // Faces at 0.1 / 5.6 etc. cut voxels, which become Occupied; the explorable set is every
    // voxel the closed interior meets: x voxels 0..22, y 0..15, z 0..11.
    const Aabb interior{Vec3(0.1, 0.1, 0.1), Vec3(5.6, 3.9, 2.9)};
    const GroundTruth gt(room(interior, 0.4), grown(interior, 0.4), Vec3(3, 2, 1.5), quarterMetre());
    CHECK(gt.explorableCount() == 23u * 16u * 12u);
    CHECK(gt.explorableFree().size() == 21u * 14u * 10u);
    CHECK(gt.truth(VoxelIndex(0, 5, 5)) == VoxelTruth::Occupied);
    CHECK(gt.explorableVolume() == Approx(23 * 16 * 12 / 64.0).epsilon(1e-15));
  }
}

TEST_CASE("Explorable volume stops at doors narrower than the vehicle", "[sim][ground_truth]") {
  // Two 3 x 4 x 3 m rooms split by a wall at x in [3, 3.5] with a door y in [1.5, 1.5 + w],
  // z in [0.5, 2.5]. Voxels touching the jambs are Boundary, so a door of n voxels leaves n - 2
  // free columns; the vehicle's ball needs 3: a 1.25 m door passes, a 1.0 m door does not.
  const Aabb interior{Vec3(0, 0, 0), Vec3(6.5, 4, 3)};
  const auto build = [&](double door) {
    World w = room(interior, 0.5);
    const double y1 = 1.5, y2 = 1.5 + door;
    real::sim::addBox(w, Vec3(3.25, y1 / 2, 1.5), Vec3(0.5, y1, 3));
    real::sim::addBox(w, Vec3(3.25, (y2 + 4) / 2, 1.5), Vec3(0.5, 4 - y2, 3));
    real::sim::addBox(w, Vec3(3.25, (y1 + y2) / 2, 0.25), Vec3(0.5, door, 0.5));
    real::sim::addBox(w, Vec3(3.25, (y1 + y2) / 2, 2.75), Vec3(0.5, door, 0.5));
    return GroundTruth(w, grown(interior, 0.5), Vec3(1.5, 2, 1.5), quarterMetre());
  };
  const auto reachesFarRoom = [](const GroundTruth& gt) {
    for (const VoxelIndex& v : gt.explorableFree()) {
      if (v.x() >= 15) return true;  // x >= 3.75 m
    }
    return false;
  };
  const GroundTruth wide = build(1.25), narrow = build(1.0);
  CHECK(reachesFarRoom(wide));
  CHECK_FALSE(reachesFarRoom(narrow));
  // The far room alone holds 10 x 14 x 10 free voxels (x 3.75..6.25 m, inside its Boundary shell).
  CHECK(wide.explorableFree().size() > narrow.explorableFree().size() + 10u * 14u * 10u);
}

TEST_CASE("Coverage counts correctly classified explorable voxels", "[sim][ground_truth]") {
  const Aabb interior{Vec3(0, 0, 0), Vec3(4, 3, 2)};
  const Aabb V = grown(interior, 0.5);
  const GroundTruth gt(room(interior, 0.5), V, Vec3(2, 1.5, 1), quarterMetre());
  GridMap map(V, 0.25);
  SECTION("an empty map covers nothing") {
    const auto c = gt.coverage(map);
    CHECK(c.total == gt.explorableCount());
    CHECK(c.coverage == 0.0);
    CHECK(c.known_fraction == 0.0);
  }
  SECTION("a perfect map covers everything") {
    int flip = 0;
    for (const VoxelIndex& v : gt.explorableFree()) map.set(v, Occupancy::Free);
    for (const VoxelIndex& v : gt.explorableOccupied()) {
      // Boundary voxels may honestly be read either way: alternate to show both count.
      const bool boundary = gt.truth(v) == VoxelTruth::Boundary;
      map.set(v, boundary && (flip++ % 2) ? Occupancy::Free : Occupancy::Occupied);
    }
    const auto c = gt.coverage(map);
    CHECK(c.coverage == 1.0);
    CHECK(c.known_fraction == 1.0);
    CHECK(c.explored_volume_m3 == gt.explorableVolume());
  }
  SECTION("a map that calls everything free") {
    map.fill(Occupancy::Free);
    std::size_t boundary = 0;
    for (const VoxelIndex& v : gt.explorableOccupied()) boundary += gt.truth(v) == VoxelTruth::Boundary;
    const auto c = gt.coverage(map);
    CHECK(c.known_fraction == 1.0);
    CHECK(c.correct == gt.explorableFree().size() + boundary);
  }
  SECTION("wrong labels are counted by kind and every voxel is counted once") {
    // Walls off the voxel grid (0.1 m into a voxel) so that the room has Occupied voxels, not
    // only Boundary ones. Free voxels: the first 7 called occupied, the next 5 left unknown,
    // the rest free. Occupied voxels: the first 3 called free, the rest occupied; Boundary
    // voxels called free, which is right for them.
    const Aabb off{Vec3(0.1, 0.1, 0.1), Vec3(4.1, 3.1, 2.1)};
    const GroundTruth gt(room(off, 0.5), V, Vec3(2, 1.5, 1), quarterMetre());
    const auto& free = gt.explorableFree();
    REQUIRE(free.size() > 12);
    for (std::size_t i = 0; i < free.size(); ++i) {
      if (i < 7) map.set(free[i], Occupancy::Occupied);
      if (i >= 12) map.set(free[i], Occupancy::Free);
    }
    std::size_t occupied_seen = 0, boundary = 0;
    for (const VoxelIndex& v : gt.explorableOccupied()) {
      if (gt.truth(v) == VoxelTruth::Boundary) {
        ++boundary;
        map.set(v, Occupancy::Free);
      } else {
        map.set(v, occupied_seen++ < 3 ? Occupancy::Free : Occupancy::Occupied);
      }
    }
    REQUIRE(occupied_seen > 3);
    const auto c = gt.coverage(map);
    CHECK(c.free_as_occupied == 7u);
    CHECK(c.occupied_as_free == 3u);
    CHECK(c.known == c.total - 5u);
    CHECK(c.correct == (free.size() - 12u) + (occupied_seen - 3u) + boundary);
    CHECK(c.correct + (c.total - c.known) + c.free_as_occupied + c.occupied_as_free == c.total);
  }
  REQUIRE_THROWS_WITH(gt.coverage(GridMap(V, 0.3)),
                      "GroundTruth::coverage: map resolution 0.3 differs from the ground truth's 0.25");
}

TEST_CASE("Ground truth uses MapView's voxel range and reports a blocked start", "[sim][ground_truth]") {
  const Aabb V{Vec3(-0.4, 0.1, 0.0), Vec3(3.1, 2.0, 1.3)};
  const GroundTruth gt(World{}, V, Vec3(1.5, 1, 0.6), quarterMetre());
  const GridMap map(V, 0.25);
  const VoxelIndex lo = map.lowestVoxel(), hi = map.lowestVoxel() + map.dims() - VoxelIndex::Ones();
  CHECK_NOTHROW(gt.truth(lo));
  CHECK_NOTHROW(gt.truth(hi));
  REQUIRE_THROWS_WITH(gt.truth(lo - VoxelIndex(1, 0, 0)), Catch::Contains("lies outside V"));
  REQUIRE_THROWS_WITH(gt.truth(hi + VoxelIndex(0, 0, 1)), Catch::Contains("lies outside V"));
  // No walls: everything is reachable but V's faces, where the ball would leave V.
  CHECK(gt.explorableFree().size() == static_cast<std::size_t>(map.dims().prod()));

  World wall;
  real::sim::addBox(wall, Vec3(1.5, 1, 0.6), Vec3(0.2, 4, 4));
  const GroundTruth blocked(wall, V, Vec3(1.45, 1, 0.6), quarterMetre());
  CHECK(blocked.status() == real::sim::GroundTruthStatus::StartBlocked);
  CHECK(blocked.explorableCount() == 0);
}

TEST_CASE("Ground truth rejects bad input", "[sim][ground_truth]") {
  GroundTruthOptions bad;
  bad.resolution = 0.0;
  const Aabb V{Vec3::Zero(), Vec3::Ones()};
  REQUIRE_THROWS_WITH(GroundTruth(World{}, V, Vec3::Constant(0.5), bad),
                      "GroundTruthOptions.resolution must be > 0, got 0");
  REQUIRE_THROWS_WITH(GroundTruth(World{}, Aabb{Vec3::Ones(), Vec3::Zero()}, Vec3::Constant(0.5)),
                      Catch::StartsWith("GroundTruth bounds.max must exceed .min"));
  REQUIRE_THROWS_WITH(GroundTruth(World{}, V, Vec3(0.5, NAN, 0.5)),
                      Catch::StartsWith("GroundTruth start_W must be finite"));
}
