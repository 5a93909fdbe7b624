#include "real/baselines/nbvp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace real {

void NbvpOptions::validate() const {
  vehicle.validate("NbvpOptions.vehicle");
  detail::requireNonNegative(lambda, "NbvpOptions.lambda");
  if (extension_range) detail::requirePositive(*extension_range, "NbvpOptions.extension_range");
  detail::require(initial_nodes >= 2, "NbvpOptions.initial_nodes must be >= 2, got " + std::to_string(initial_nodes));
  detail::require(max_nodes >= initial_nodes, "NbvpOptions.max_nodes must be >= initial_nodes (" +
                                                  std::to_string(initial_nodes) + "), got " + std::to_string(max_nodes));
  detail::requireNonNegative(zero_gain, "NbvpOptions.zero_gain");
  if (gain_range) detail::requirePositive(*gain_range, "NbvpOptions.gain_range");
  detail::require(attempts_per_node >= 1,
                  "NbvpOptions.attempts_per_node must be >= 1, got " + std::to_string(attempts_per_node));
}

std::vector<int> NbvTree::bestBranch() const {
  std::vector<int> branch;
  for (int k = best; k > 0; k = nodes[static_cast<std::size_t>(k)].parent) branch.push_back(k);
  std::reverse(branch.begin(), branch.end());
  return branch;
}

double visibleUnmappedVolume(const MapView& map, const PinholeCamera& camera, const Vec3& p_W, double yaw,
                             double range) {
  const double res = map.resolution();
  const Eigen::Isometry3d T_CW = cameraPoseFromBody(p_W, yaw).inverse();
  const Aabb& V = map.bounds();
  const VoxelIndex lo = map.voxelOf((p_W.array() - range).max(V.min.array()).matrix());
  const VoxelIndex hi = map.voxelOf((p_W.array() + range).min(V.max.array()).matrix());
  const double range2 = range * range;
  const double step = 0.5 * res;
  std::size_t count = 0;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex v(x, y, z);
        if (map.occupancy(v) != Occupancy::Unknown || !map.inBounds(v)) continue;
        const Vec3 c = map.centerOf(v);
        const Vec3 d = c - p_W;
        if (d.squaredNorm() > range2) continue;
        const Vec3 q = T_CW * c;  // in the optical frame
        if (q.z() <= 1e-9) continue;
        const double u = camera.fx * q.x() / q.z() + camera.cx, w = camera.fy * q.y() / q.z() + camera.cy;
        if (u < 0.0 || u > camera.width || w < 0.0 || w > camera.height) continue;
        const double length = d.norm();
        const int n = static_cast<int>(std::ceil(length / step));
        bool hidden = false;
        for (int k = 1; k < n && !hidden; ++k) {
          const VoxelIndex s = map.voxelOf(p_W + d * (static_cast<double>(k) / n));
          if (s == v) break;
          hidden = map.occupancy(s) == Occupancy::Occupied;
        }
        if (!hidden) ++count;
      }
  return static_cast<double>(count) * res * res * res;
}

NbvTree growNbvTree(const MapView& map, const FlatState& root, const std::vector<NbvNode>& previous_branch,
                    NbvSampler& sampler, const NbvpOptions& o) {
  root.validate("growNbvTree root");
  NbvTree tree;
  NbvNode r;
  r.p_W = root.p_W;
  r.yaw = root.yaw;
  tree.nodes.push_back(r);
  const double edge_radius = o.vehicle.sampleClearance();
  const double range = o.gainRange();
  const Aabb& V = map.bounds();
  const auto add = [&](const Vec3& p, double yaw, int parent) {
    const NbvNode& from = tree.nodes[static_cast<std::size_t>(parent)];
    NbvNode n;
    n.p_W = p;
    n.yaw = yaw;
    n.parent = parent;
    n.cost = from.cost + (p - from.p_W).norm();
    n.visible = visibleUnmappedVolume(map, o.vehicle.camera, p, yaw, range);
    n.gain = from.gain + n.visible * std::exp(-o.lambda * n.cost);
    tree.nodes.push_back(n);
    const int k = static_cast<int>(tree.nodes.size()) - 1;
    if (n.gain > tree.nodes[static_cast<std::size_t>(tree.best)].gain) tree.best = k;
  };
  // The rest of the last best branch, as far as it is still clear.
  int parent = 0;
  for (const NbvNode& b : previous_branch) {
    if (static_cast<int>(tree.nodes.size()) >= o.max_nodes) break;
    const Vec3& from = tree.nodes[static_cast<std::size_t>(parent)].p_W;
    if (!V.contains(b.p_W) || !map.isCapsuleFree(from, b.p_W, edge_radius)) break;
    add(b.p_W, b.yaw, parent);
    parent = static_cast<int>(tree.nodes.size()) - 1;
  }
  const auto gainFound = [&] { return tree.nodes[static_cast<std::size_t>(tree.best)].gain > o.zero_gain; };
  const double ext = o.extensionRange();
  constexpr double kPi = 3.14159265358979323846;
  const std::size_t budget = static_cast<std::size_t>(o.attempts_per_node) * static_cast<std::size_t>(o.max_nodes);
  while (static_cast<int>(tree.nodes.size()) < o.max_nodes &&
         (static_cast<int>(tree.nodes.size()) < o.initial_nodes || !gainFound())) {
    if (tree.samples >= budget) break;
    ++tree.samples;
    // One draw per declaration, z first: a call's arguments are evaluated in an unspecified
    // order (GCC right to left, clang left to right), and the samples must not depend on the
    // compiler; z, y, x is GCC's order, the one the published runs used.
    const double uz = sampler.uniform(), uy = sampler.uniform(), ux = sampler.uniform();
    const Vec3 s(V.min.x() + ux * (V.max.x() - V.min.x()), V.min.y() + uy * (V.max.y() - V.min.y()),
                 V.min.z() + uz * (V.max.z() - V.min.z()));
    const double yaw = wrapAngle((2.0 * sampler.uniform() - 1.0) * kPi);
    int nearest = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < tree.nodes.size(); ++k) {
      const double d = (tree.nodes[k].p_W - s).squaredNorm();
      if (d < best_d) {
        best_d = d;
        nearest = static_cast<int>(k);
      }
    }
    const Vec3& from = tree.nodes[static_cast<std::size_t>(nearest)].p_W;
    const double dist = std::sqrt(best_d);
    if (dist < 1e-6) continue;
    const Vec3 p = dist > ext ? Vec3(from + (s - from) * (ext / dist)) : s;
    if (!V.contains(p) || !map.isCapsuleFree(from, p, edge_radius)) continue;
    add(p, yaw, nearest);
  }
  if (gainFound()) {
    tree.status = NbvStatus::Found;
  } else {
    tree.status = tree.nodes.size() >= static_cast<std::size_t>(o.max_nodes) ? NbvStatus::NoGain : NbvStatus::Stuck;
  }
  return tree;
}

}  // namespace real
