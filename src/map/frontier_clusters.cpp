#include "real/map/frontier_clusters.hpp"

#include <Eigen/Dense>

namespace real {

void FrontierClusterOptions::validate() const {
  detail::requirePositive(max_radius, "FrontierClusterOptions.max_radius");
}

FrontierClusters::FrontierClusters(const Frontier& frontier, const FrontierClusterOptions& options)
    : frontier_(&frontier), options_(options), grid_(frontier.map()) {
  options_.validate();
  owner_.assign(grid_.size(), 0);
  stamp_.assign(grid_.size(), 0);
  ClusterUpdate ignored;
  form(frontier.cells(), ignored);
}

std::uint64_t FrontierClusters::clusterOf(const VoxelIndex& v) const {
  return grid_.contains(v) ? owner_[grid_.linear(v)] : 0;
}

const FrontierCluster* FrontierClusters::find(std::uint64_t id) const {
  const auto it = index_.find(id);
  return it == index_.end() ? nullptr : &clusters_[it->second];
}

void FrontierClusters::dissolve(std::uint64_t id, std::vector<VoxelIndex>& pool, ClusterUpdate& out) {
  const auto it = index_.find(id);
  if (it == index_.end()) return;
  const std::size_t pos = it->second;
  for (const VoxelIndex& v : clusters_[pos].cells) {
    owner_[grid_.linear(v)] = 0;
    if (frontier_->contains(v)) pool.push_back(v);
  }
  out.removed.push_back(id);
  index_.erase(it);
  if (pos + 1 != clusters_.size()) {
    clusters_[pos] = std::move(clusters_.back());
    index_[clusters_[pos].id] = pos;
  }
  clusters_.pop_back();
}

ClusterUpdate FrontierClusters::update(const FrontierUpdate& delta) {
  ClusterUpdate out;
  std::vector<std::uint64_t> dirty;
  for (const VoxelIndex& v : delta.removed) {
    const std::uint64_t id = clusterOf(v);
    if (id != 0) dirty.push_back(id);
  }
  for (const VoxelIndex& v : delta.F_new) {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::uint64_t id = clusterOf(v + VoxelIndex(dx, dy, dz));
          if (id != 0) dirty.push_back(id);
        }
  }
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  std::vector<VoxelIndex> pool;
  for (const std::uint64_t id : dirty) dissolve(id, pool, out);
  for (const VoxelIndex& v : delta.F_new) {
    if (frontier_->contains(v)) pool.push_back(v);
  }
  form(std::move(pool), out);
  return out;
}

// Groups `cells` (frontier cells owned by no cluster; duplicates allowed) by 26-connectivity,
// splits each group across its principal axis until it fits max_radius, and stores the parts.
void FrontierClusters::form(std::vector<VoxelIndex> cells, ClusterUpdate& out) {
  if (stamp_value_ > 0xFFFFFFF0u) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    stamp_value_ = 0;
  }
  const std::uint32_t pool_mark = ++stamp_value_;  // in the pool, not yet grouped
  const std::uint32_t grouped = ++stamp_value_;
  std::vector<VoxelIndex> unique;
  unique.reserve(cells.size());
  for (const VoxelIndex& v : cells) {
    std::uint32_t& s = stamp_[grid_.linear(v)];
    if (s == pool_mark) continue;
    s = pool_mark;
    unique.push_back(v);
  }
  const MapView& map = frontier_->map();

  const auto store = [&](std::vector<VoxelIndex> members) {
    FrontierCluster c;
    c.id = next_id_++;
    c.size = members.size();
    c.box.min = c.box.max = map.centerOf(members.front());
    for (const VoxelIndex& v : members) {
      const Vec3 p = map.centerOf(v);
      c.p_W += p;
      c.box.min = c.box.min.cwiseMin(p);
      c.box.max = c.box.max.cwiseMax(p);
      owner_[grid_.linear(v)] = c.id;
    }
    c.p_W /= double(c.size);
    c.cells = std::move(members);
    index_[c.id] = clusters_.size();
    out.created.push_back(c.id);
    clusters_.push_back(std::move(c));
  };

  // Recursive principal-axis split (explicit stack).
  const auto split = [&](std::vector<VoxelIndex> group) {
    std::vector<std::vector<VoxelIndex>> stack;
    stack.push_back(std::move(group));
    while (!stack.empty()) {
      std::vector<VoxelIndex> g = std::move(stack.back());
      stack.pop_back();
      Vec3 mean = Vec3::Zero();
      for (const VoxelIndex& v : g) mean += map.centerOf(v);
      mean /= double(g.size());
      double worst2 = 0.0;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const VoxelIndex& v : g) {
        const Vec3 d = map.centerOf(v) - mean;
        worst2 = std::max(worst2, d.squaredNorm());
        cov += d * d.transpose();
      }
      if (worst2 <= options_.max_radius * options_.max_radius) {
        store(std::move(g));
        continue;
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      const Vec3 axis = eig.eigenvectors().col(2);  // largest eigenvalue last
      std::vector<VoxelIndex> a, b;
      for (const VoxelIndex& v : g) ((map.centerOf(v) - mean).dot(axis) > 0.0 ? a : b).push_back(v);
      if (a.empty() || b.empty()) {  // cannot happen for distinct cells; never loop forever
        store(std::move(g));
        continue;
      }
      stack.push_back(std::move(a));
      stack.push_back(std::move(b));
    }
  };

  std::vector<VoxelIndex> queue;
  for (const VoxelIndex& seed : unique) {
    std::uint32_t& s = stamp_[grid_.linear(seed)];
    if (s != pool_mark) continue;
    s = grouped;
    queue.assign(1, seed);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const VoxelIndex v = queue[head];
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const VoxelIndex n = v + VoxelIndex(dx, dy, dz);
            if (!grid_.contains(n)) continue;
            std::uint32_t& sn = stamp_[grid_.linear(n)];
            if (sn != pool_mark) continue;
            sn = grouped;
            queue.push_back(n);
          }
    }
    split(queue);
  }
}

}  // namespace real
