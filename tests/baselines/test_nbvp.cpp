#include <catch2/catch.hpp>

#include <cmath>

#include <real/baselines/nbvp.hpp>
#include <real/map/grid_map.hpp>

using real::Aabb;
using real::GridMap;
using real::NbvpOptions;
using real::NbvStatus;
using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;

namespace {

const real::PinholeCamera kCamera = real::PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 160, 120, 6.0);

/// Reference for an all-unknown map: the voxel centres inside V whose bearing from p, in the
/// body frame at `yaw`, lies within half of each field of view, and within `range`. Angles by
/// atan2 (a different route from the projection through the camera model).
std::size_t referenceInView(const GridMap& map, const Vec3& p, double yaw, double range, double max_x) {
  std::size_t n = 0;
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Vec3 c = map.centerOf(VoxelIndex(x, y, z));
        if (c.x() > max_x) continue;
        const Vec3 d = c - p;
        const double fwd = std::cos(yaw) * d.x() + std::sin(yaw) * d.y();
        const double left = -std::sin(yaw) * d.x() + std::cos(yaw) * d.y();
        if (fwd <= 0.0 || d.norm() > range) continue;
        if (std::abs(std::atan2(left, fwd)) > kCamera.horizontalFov() / 2) continue;
        if (std::abs(std::atan2(d.z(), fwd)) > kCamera.verticalFov() / 2) continue;
        ++n;
      }
  return n;
}

NbvpOptions optionsFor(const Aabb& V) {
  NbvpOptions o;
  o.vehicle.bounds = V;
  o.vehicle.camera = kCamera;
  return o;
}

real::FlatState at(const Vec3& p, double yaw = 0.0) {
  real::FlatState s;
  s.p_W = p;
  s.yaw = yaw;
  return s;
}

}  // namespace

TEST_CASE("Visible unmapped volume counts the frustum, hidden voxels left out", "[baselines]") {
  const Aabb V{Vec3(0, 0, 0), Vec3(12, 12, 3)};
  GridMap map(V, 0.3);
  // Off the voxel lattice, so that no voxel centre lies on a face of the frustum.
  const Vec3 p(3.1, 6.07, 1.33);
  const double voxel = 0.027;  // [m^3]
  for (double yaw : {0.0, 0.7, -2.0}) {
    const double v = real::visibleUnmappedVolume(map, kCamera, p, yaw, 6.0);
    // Both are exact tests of the same cone: only a centre within rounding of a face could
    // differ; two voxels of margin allow for that.
    const double ref = static_cast<double>(referenceInView(map, p, yaw, 6.0, 1e9)) * voxel;
    CHECK(v == Approx(ref).margin(2 * voxel));
    CHECK(v > 100 * voxel);
  }
  // A solid wall at x in [5.4, 5.7] hides everything behind it; the wall's own voxels are known.
  map.setBox(Aabb{Vec3(5.4, 0, 0), Vec3(5.7, 12, 3)}, Occupancy::Occupied);
  const double hidden = real::visibleUnmappedVolume(map, kCamera, p, 0.0, 6.0);
  CHECK(hidden == Approx(static_cast<double>(referenceInView(map, p, 0.0, 6.0, 5.4)) * voxel).margin(2 * voxel));
  // Known free voxels are not unmapped.
  map.fill(Occupancy::Free);
  CHECK(real::visibleUnmappedVolume(map, kCamera, p, 0.0, 6.0) == 0.0);
}

TEST_CASE("The NBVP tree grows in known free space with the gain formula", "[baselines]") {
  const Aabb V{Vec3(0, 0, 0), Vec3(16, 10, 3)};
  GridMap map(V, 0.3);
  // Known free on the left half, a pillar in it, unknown on the right half.
  map.setBox(Aabb{Vec3(0, 0, 0), Vec3(8, 10, 3)}, Occupancy::Free);
  map.setBox(Aabb{Vec3(3.5, 3.5, 0), Vec3(4.5, 6.5, 3)}, Occupancy::Occupied);
  NbvpOptions o = optionsFor(V);
  real::NbvSampler sampler(7);
  const real::NbvTree tree = real::growNbvTree(map, at(Vec3(1.5, 5, 1.5)), {}, sampler, o);
  REQUIRE(tree.status == NbvStatus::Found);
  REQUIRE(tree.nodes.size() >= static_cast<std::size_t>(o.initial_nodes));
  double best = 0.0;
  for (std::size_t k = 1; k < tree.nodes.size(); ++k) {
    const real::NbvNode& n = tree.nodes[k];
    const real::NbvNode& parent = tree.nodes[static_cast<std::size_t>(n.parent)];
    REQUIRE(n.parent >= 0);
    REQUIRE(static_cast<std::size_t>(n.parent) < k);
    // Edges are at most the extension range, clear in known free space, inside V.
    CHECK((n.p_W - parent.p_W).norm() <= o.extensionRange() + 1e-9);
    CHECK(map.isCapsuleFree(parent.p_W, n.p_W, o.vehicle.vehicle_radius));
    CHECK(V.contains(n.p_W));
    // Gain(n) = Gain(parent) + Visible(xi) exp(-lambda c), c the path length from the root.
    CHECK(n.cost == Approx(parent.cost + (n.p_W - parent.p_W).norm()));
    const double visible = real::visibleUnmappedVolume(map, o.vehicle.camera, n.p_W, n.yaw, o.gainRange());
    CHECK(n.visible == Approx(visible));
    CHECK(n.gain == Approx(parent.gain + visible * std::exp(-o.lambda * n.cost)));
    best = std::max(best, n.gain);
  }
  CHECK(tree.nodes[static_cast<std::size_t>(tree.best)].gain == best);
  const auto branch = tree.bestBranch();
  REQUIRE(!branch.empty());
  CHECK(branch.back() == tree.best);
  CHECK(tree.nodes[static_cast<std::size_t>(branch.front())].parent == 0);

  // The same seed gives the same tree; another seed another.
  real::NbvSampler again(7), other(8);
  const real::NbvTree same = real::growNbvTree(map, at(Vec3(1.5, 5, 1.5)), {}, again, o);
  const real::NbvTree different = real::growNbvTree(map, at(Vec3(1.5, 5, 1.5)), {}, other, o);
  REQUIRE(same.nodes.size() == tree.nodes.size());
  for (std::size_t k = 0; k < tree.nodes.size(); ++k) CHECK(same.nodes[k].p_W == tree.nodes[k].p_W);
  CHECK(different.nodes[1].p_W != tree.nodes[1].p_W);

  // The rest of the best branch is re-inserted first, as a chain from the root.
  std::vector<real::NbvNode> rest;
  for (int k : branch) rest.push_back(tree.nodes[static_cast<std::size_t>(k)]);
  real::NbvSampler s3(9);
  const real::NbvTree next = real::growNbvTree(map, at(Vec3(1.5, 5, 1.5)), rest, s3, o);
  for (std::size_t k = 0; k < rest.size(); ++k) {
    CHECK(next.nodes[k + 1].p_W == rest[k].p_W);
    CHECK(next.nodes[k + 1].parent == static_cast<int>(k));
  }
}

TEST_CASE("An NBVP tree without gain ends exploration, one without free space is stuck", "[baselines]") {
  const Aabb V{Vec3(0, 0, 0), Vec3(8, 8, 3)};
  GridMap map(V, 0.3);
  map.fill(Occupancy::Free);
  NbvpOptions o = optionsFor(V);
  real::NbvSampler sampler(1);
  const real::NbvTree done = real::growNbvTree(map, at(Vec3(4, 4, 1.5)), {}, sampler, o);
  CHECK(done.status == NbvStatus::NoGain);
  CHECK(done.nodes.size() == static_cast<std::size_t>(o.max_nodes));
  // Unknown everywhere but a 0.9 m cube around the vehicle: its own ball touches unknown
  // voxels, so no edge can leave it.
  GridMap closed(V, 0.3);
  closed.setBox(Aabb{Vec3(3.6, 3.6, 1.1), Vec3(4.4, 4.4, 1.9)}, Occupancy::Free);
  o.attempts_per_node = 2;
  const real::NbvTree stuck = real::growNbvTree(closed, at(Vec3(4, 4, 1.5)), {}, sampler, o);
  CHECK(stuck.status == NbvStatus::Stuck);
  CHECK(stuck.nodes.size() == 1);
  CHECK(stuck.samples == static_cast<std::size_t>(2 * o.max_nodes));
}

TEST_CASE("NbvpOptions rejects bad values by name", "[baselines]") {
  const NbvpOptions o = optionsFor(Aabb{Vec3(0, 0, 0), Vec3(8, 8, 3)});
  REQUIRE_NOTHROW(o.validate());
  NbvpOptions bad = o;
  bad.lambda = -1.0;
  REQUIRE_THROWS_WITH(bad.validate(), "NbvpOptions.lambda must be >= 0, got -1");
  bad = o;
  bad.max_nodes = 10;
  REQUIRE_THROWS_WITH(bad.validate(), "NbvpOptions.max_nodes must be >= initial_nodes (30), got 10");
  bad = o;
  bad.initial_nodes = 1;
  REQUIRE_THROWS_WITH(bad.validate(), "NbvpOptions.initial_nodes must be >= 2, got 1");
  bad = o;
  bad.extension_range = 0.0;
  REQUIRE_THROWS_WITH(bad.validate(), "NbvpOptions.extension_range must be > 0, got 0");
  bad = o;
  bad.gain_range = std::nan("");
  REQUIRE_THROWS_WITH(bad.validate(), "NbvpOptions.gain_range must be > 0, got nan");
  bad = o;
  bad.attempts_per_node = 0;
  REQUIRE_THROWS_WITH(bad.validate(), "NbvpOptions.attempts_per_node must be >= 1, got 0");
  bad = o;
  bad.vehicle.yaw_rate_max = -1.0;
  REQUIRE_THROWS_WITH(bad.validate(), "NbvpOptions.vehicle.yaw_rate_max must be > 0, got -1");
  bad = o;
  bad.vehicle.check_period = 0.0;
  REQUIRE_THROWS_WITH(bad.validate(), "NbvpOptions.vehicle.check_period must be > 0, got 0");
  real::NbvSampler sampler(1);
  GridMap map(o.vehicle.bounds, 0.3);
  REQUIRE_THROWS_WITH(real::growNbvTree(map, at(Vec3(std::nan(""), 1, 1)), {}, sampler, o),
                      "growNbvTree root.p_W must be finite, got (nan, 1, 1)");
}
