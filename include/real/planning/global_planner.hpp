#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "real/core/error.hpp"
#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/planning/astar.hpp"
#include "real/planning/frontier_tour.hpp"
#include "real/planning/pose_graph.hpp"

namespace real {

/// One frontier cluster C_w of F_map as the global planner needs it (III.F): its centre p_w and
/// its size S_w. The map layer's cluster type converts to this.
struct FrontierTarget {
  int id = 0;                    ///< the caller's identifier, reported back in the plan
  Vec3 centre_W = Vec3::Zero();  ///< [m] centre p_w (may lie in unknown space)
  double size = 0.0;             ///< S_w, e.g. the number of frontier voxels (> 0)
  /// [m] optional member cells (frontier voxels are known free) used for pairing when no node
  /// sees the centre: the centre of a cluster that bends round a corner, or that spans the top
  /// and bottom of a corridor, lies in unknown or occupied space that no node can see through,
  /// although its cells are in plain view. Empty = the paper's centre-only pairing.
  std::vector<Vec3> sight_points_W;
};

/// How the costs l_tot from the start to every paired node are found. Both give the same costs
/// (tested); one Dijkstra settles every paired node in one pass, while A* per cluster repeats
/// the search W times. BM_GlobalPlan measures the default.
enum class GlobalSearch {
  SingleDijkstra,   ///< one Dijkstra from the start, stopped when every paired node is settled
  AStarPerCluster,  ///< one A* per paired node, as the paper describes
};

/// The value's name, e.g. "single-dijkstra" (static storage).
inline const char* toString(GlobalSearch value) {
  switch (value) {
    case GlobalSearch::SingleDijkstra: return "single-dijkstra";
    case GlobalSearch::AStarPerCluster: return "a-star-per-cluster";
  }
  return "unknown";
}

/// How the global planner picks its target among the reachable clusters.
enum class TargetChoice {
  Gain,  ///< the paper's eq. 6: argmax S_w exp(-zeta l_tot), chosen afresh at every plan
  Tour,  ///< the first cluster of the shortest open tour over the nearest clusters, with commitment
  /// Gain while more clusters are reachable than the tour orders (tour_sites), Tour once they
  /// all fit in it: the end of an exploration, where eq. 6 alternates between far ends.
  GainThenTour,
};

/// The value's name, e.g. "gain" (static storage).
inline const char* toString(TargetChoice value) {
  switch (value) {
    case TargetChoice::Gain: return "gain";
    case TargetChoice::Tour: return "tour";
    case TargetChoice::GainThenTour: return "gain-then-tour";
  }
  return "unknown";
}

/// Options of the global exploration planner (III.F).
struct GlobalPlannerOptions {
  /// [1/m] zeta of eq. 6: each metre of path scales the gain by exp(-zeta). With S_w counted in
  /// voxels, 0.1 means a cluster 10 m farther away must be e ~ 2.7 times larger to win.
  double zeta = 0.1;
  /// [m] radius of the line-of-sight capsule from a node towards a cluster centre. Thin on
  /// purpose: it asks whether the camera can see the cluster, not whether the vehicle fits.
  double sight_radius = 0.1;
  /// [m] the last part of the sight line before the centre that is not checked, because the
  /// centre of a cluster of frontier voxels may lie in the unknown space they border. Default:
  /// 1.5 voxels of the paper's 0.3 m map.
  double sight_stop_distance = 0.45;
  GlobalSearch search = GlobalSearch::SingleDijkstra;
  /// [-] how many of the nodes nearest to a cluster's sight points (within r_max of one) try
  /// them when no node within r_max sees the centre itself (bounds the extra line-of-sight
  /// queries).
  int sight_point_nodes = 10;
  /// [rad] prefer nodes that see a cluster within this elevation (the sight line's angle above
  /// or below the horizontal): a level camera sees only within half its vertical FoV, and a
  /// node right above a frontier on the floor has it in line of sight but never in view, so
  /// the vehicle arrived, saw nothing and came back (docs/architecture.md, "Pairing within the
  /// camera's view"). Nodes beyond the limit are tried only when no node within it sees the
  /// cluster, so no cluster loses its pairing. nullopt: elevation is not looked at (the paper).
  /// The Explorer sets it to half the camera's vertical FoV less the mount's pitch.
  std::optional<double> sight_elevation_limit;
  /// How the target is chosen. Tour (not in the paper; docs/architecture.md, "Global target: a
  /// tour") orders the tour_sites reachable clusters nearest by l_tot into the shortest open path
  /// from the vehicle (graph distances, shortestOpenTour) and flies to its first; a target
  /// committed to by an earlier plan is kept while the best tour that starts with it is at most
  /// keep_ratio times the best tour plus keep_margin.
  TargetChoice choice = TargetChoice::Gain;
  /// [-] how many clusters (the nearest by graph distance) the tour orders; 1 .. kMaxTourSites.
  int tour_sites = 8;
  /// [-] hysteresis on the tour length for keeping the committed target (>= 1).
  double keep_ratio = 1.25;
  /// [m] hysteresis on the tour length for keeping the committed target, added to keep_ratio's.
  double keep_margin = 3.0;
  /// [m] a cluster whose centre lies this close to the committed target's centre is that target
  /// (a cluster's id changes whenever its cells do).
  double keep_radius = 2.0;

  void validate() const {
    detail::require(tour_sites >= 1 && tour_sites <= static_cast<int>(kMaxTourSites),
                    "GlobalPlannerOptions.tour_sites must be in [1, " + std::to_string(kMaxTourSites) + "], got " +
                        std::to_string(tour_sites));
    detail::require(std::isfinite(keep_ratio) && keep_ratio >= 1.0,
                    "GlobalPlannerOptions.keep_ratio must be >= 1, got " + std::to_string(keep_ratio));
    detail::requireNonNegative(keep_margin, "GlobalPlannerOptions.keep_margin");
    detail::requireNonNegative(keep_radius, "GlobalPlannerOptions.keep_radius");

    if (sight_elevation_limit) {
      detail::require(*sight_elevation_limit > 0.0 && *sight_elevation_limit <= 1.5707963267948966,
                      "GlobalPlannerOptions.sight_elevation_limit must be in (0, pi/2], got " +
                          detail::toString(*sight_elevation_limit));
    }
    detail::require(sight_point_nodes >= 0, "GlobalPlannerOptions.sight_point_nodes must be >= 0, got " +
                                                std::to_string(sight_point_nodes));
    detail::requireNonNegative(zeta, "GlobalPlannerOptions.zeta");
    detail::requireNonNegative(sight_radius, "GlobalPlannerOptions.sight_radius");
    detail::requireNonNegative(sight_stop_distance, "GlobalPlannerOptions.sight_stop_distance");
  }
};

/// Expected outcomes of a global planning step.
enum class GlobalPlanStatus {
  Found,               ///< a path to the best cluster (eq. 6) was chosen
  NoReachableCluster,  ///< no cluster is paired with a reachable node: exploration is finished
  StartNotConnected,   ///< the current position sees no node through clear space
};

/// The value's name, e.g. "found" (static storage).
inline const char* toString(GlobalPlanStatus value) {
  switch (value) {
    case GlobalPlanStatus::Found: return "found";
    case GlobalPlanStatus::NoReachableCluster: return "no-reachable-cluster";
    case GlobalPlanStatus::StartNotConnected: return "start-not-connected";
  }
  return "unknown";
}

/// Why a cluster is or is not a candidate.
enum class CandidateStatus {
  Reachable,     ///< paired with a node that the start reaches; `gain` holds eq. 6
  NoNodeInSight, ///< no node within r_max has line of sight to the centre
  Unreachable,   ///< paired, but the paired node is not connected to the start
};

/// The value's name, e.g. "reachable" (static storage).
inline const char* toString(CandidateStatus value) {
  switch (value) {
    case CandidateStatus::Reachable: return "reachable";
    case CandidateStatus::NoNodeInSight: return "no-node-in-sight";
    case CandidateStatus::Unreachable: return "unreachable";
  }
  return "unknown";
}

/// One cluster's pairing and gain, kept for inspection.
struct GlobalCandidate {
  int cluster_id = 0;
  CandidateStatus status = CandidateStatus::NoNodeInSight;
  std::size_t node = 0;        ///< n_w (valid unless NoNodeInSight)
  double sight_length = 0.0;   ///< [m] |p_nw - p_w| (or to the sight point seen), the pairing cost
  Vec3 seen_W = Vec3::Zero();  ///< [m] the point n_w sees: p_w, or one of the sight points
  double path_length = 0.0;    ///< [m] l_tot: graph path from the current position to n_w
  double gain = 0.0;           ///< G_G = S_w exp(-zeta l_tot), eq. 6 (0 unless Reachable)
};

/// The result of a global planning step.
struct GlobalPlanResult {
  GlobalPlanStatus status = GlobalPlanStatus::NoReachableCluster;
  int target_cluster_id = 0;       ///< the chosen C_w (when Ok)
  Vec3 target_centre_W = Vec3::Zero();
  GraphPath path;                  ///< xi_G: current position, then graph nodes up to n_w
  double final_yaw = 0.0;          ///< [rad] heading at n_w that faces the cluster centre
  std::vector<GlobalCandidate> candidates;  ///< one per input cluster, in input order
  std::size_t sight_queries = 0;  ///< line-of-sight queries made while pairing
  /// TargetChoice::Tour: the clusters of the tour flown, in visiting order (ids), its length
  /// [m] from the current position, and whether the committed target was kept over the best tour.
  std::vector<int> tour_cluster_ids;
  double tour_length = 0.0;
  bool kept_commitment = false;
};

namespace detail {

/// Line of sight from a node at p_W to a cluster centre c_W: the capsule of `radius` around the
/// segment from p_W to the point `stop` metres short of c_W is free. A node closer than `stop`
/// to the centre sees it when the ball of `radius` at the node is free.
/// The balls at the segment's far end and middle are tested first: each touches only voxels the
/// capsule touches (MapView's contract), so a ball that is not free answers "no" exactly, and a
/// sight line that fails mostly fails near the cluster (the unknown space round a frontier) or at
/// a wall between. The capsule is then walked from the far end, where the walk stops soonest: in
/// pittsburgh_mine three quarters of the clusters are seen by no node, and their sight lines
/// end in a wall a median 0.8 m short of the cluster. The capsule, and so the answer, is the
/// same either way.
inline bool hasLineOfSight(const MapView& map, const Vec3& p_W, const Vec3& c_W, double radius,
                           double stop) {
  const Vec3 d = c_W - p_W;
  const double len = d.norm();
  if (len <= stop) return map.isSphereFree(p_W, radius);
  const Vec3 end_W = c_W - d * (stop / len);
  if (!map.isSphereFree(end_W, radius) || !map.isSphereFree(0.5 * (p_W + end_W), radius)) return false;
  return map.isCapsuleFree(end_W, p_W, radius);
}

/// TargetChoice::Tour: the index (into `clusters`) of the first cluster of the tour flown, given
/// the reachable candidates of `plan` (at least one). Fills the plan's tour fields.
inline std::size_t tourTarget(const PoseGraph& graph, const std::vector<FrontierTarget>& clusters,
                              const GlobalPlannerOptions& options, const std::optional<Vec3>& committed_W,
                              GlobalPlanResult& plan) {
  std::vector<std::size_t> sites;
  for (std::size_t w = 0; w < clusters.size(); ++w) {
    if (plan.candidates[w].status == CandidateStatus::Reachable) sites.push_back(w);
  }
  std::stable_sort(sites.begin(), sites.end(), [&](std::size_t a, std::size_t b) {
    return plan.candidates[a].path_length < plan.candidates[b].path_length;
  });
  if (sites.size() > static_cast<std::size_t>(options.tour_sites)) sites.resize(static_cast<std::size_t>(options.tour_sites));
  const std::size_t n = sites.size();
  std::vector<double> from_start(n);
  for (std::size_t i = 0; i < n; ++i) from_start[i] = plan.candidates[sites[i]].path_length;
  // Graph distances between the sites' paired nodes: one Dijkstra per site, stopped when all are
  // settled. Going back through the current position is always possible, so a pair the graph
  // does not join costs at most the two legs from the start.
  std::vector<std::vector<double>> between(n, std::vector<double>(n, 0.0));
  std::vector<char> wanted(graph.size(), 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = plan.candidates[sites[i]].node;
    if (!wanted[k]) ++count;
    wanted[k] = 1;
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const SearchState st = bestFirstSearch(graph, plan.candidates[sites[i]].node, {}, std::nullopt, wanted, count);
    for (std::size_t j = i + 1; j < n; ++j) {
      const std::size_t k = plan.candidates[sites[j]].node;
      const double d = std::min(st.slot[k].closed ? st.slot[k].g : std::numeric_limits<double>::infinity(),
                                from_start[i] + from_start[j]);
      between[i][j] = between[j][i] = d;
    }
  }
  OpenTour tour = shortestOpenTour(from_start, between);
  plan.kept_commitment = false;
  if (committed_W) {
    std::size_t kept = n;
    double nearest = options.keep_radius;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = (clusters[sites[i]].centre_W - *committed_W).norm();
      if (d <= nearest) {
        nearest = d;
        kept = i;
      }
    }
    if (kept < n && kept != tour.order.front()) {
      OpenTour keeping = shortestOpenTour(from_start, between, kept);
      if (keeping.length <= options.keep_ratio * tour.length + options.keep_margin) {
        tour = std::move(keeping);
        plan.kept_commitment = true;
      }
    }
  }
  plan.tour_length = tour.length;
  plan.tour_cluster_ids.clear();
  for (std::size_t i : tour.order) plan.tour_cluster_ids.push_back(clusters[sites[i]].id);
  return sites[tour.order.front()];
}

}  // namespace detail

/// Heading that looks from p_W at target_W in the horizontal plane; `fallback` when the target
/// is straight above or below.
inline double yawFacing(const Vec3& p_W, const Vec3& target_W, double fallback) {
  const Vec3 d = target_W - p_W;
  if (std::hypot(d.x(), d.y()) < 1e-9) return fallback;
  return std::atan2(d.y(), d.x());
}

namespace detail {

/// Pairs one cluster with the node that sees it (step 1 of planGlobal): the nodes within r_max
/// of its centre, nearest first, until one has line of sight to the centre; failing that, the
/// sight_point_nodes nodes nearest to its sight points try those, nearest point first (a cell
/// is known free, so that sight line runs all the way to it). The nodes are looked up round the
/// cells, not the centre: the centre of a large cluster (the unknown room behind a doorway) can
/// be farther than r_max from every node that sees its cells (small_maze seed 2 ended
/// "finished" with a room unexplored). With sight_elevation_limit all of that is done first for
/// the node-point pairs within the limit, then for the others; each pair is tried once.
/// On success c.status becomes Unreachable (costs come next) with node, sight_length, seen_W.
inline void pairCluster(const MapView& map, const PoseGraph& graph, const FrontierTarget& cluster,
                        const GlobalPlannerOptions& options, GlobalCandidate& c, std::size_t& sight_queries) {
  const double r_max = graph.options().r_max;
  const auto inView = [&](const Vec3& p_n, const Vec3& q) {
    if (!options.sight_elevation_limit) return true;
    const Vec3 d = q - p_n;
    return std::abs(std::atan2(d.z(), std::hypot(d.x(), d.y()))) <= *options.sight_elevation_limit;
  };
  const auto pair = [&](std::size_t k, const Vec3& seen_W, double length) {
    c.status = CandidateStatus::Unreachable;
    c.node = k;
    c.sight_length = length;
    c.seen_W = seen_W;
  };
  const Vec3& p_w = cluster.centre_W;
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t k : graph.nodesWithin(p_w, r_max)) near.emplace_back((graph.node(k).p_W - p_w).squaredNorm(), k);
  std::sort(near.begin(), near.end());
  std::vector<std::pair<double, std::size_t>> by_cell;  // (distance to the nearest cell, node)
  bool by_cell_listed = false;
  const int passes = options.sight_elevation_limit ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    const bool want_in_view = pass == 0;
    for (const auto& [d2, k] : near) {
      if (inView(graph.node(k).p_W, p_w) != want_in_view) continue;
      ++sight_queries;
      if (hasLineOfSight(map, graph.node(k).p_W, p_w, options.sight_radius, options.sight_stop_distance)) {
        pair(k, p_w, std::sqrt(d2));
        return;
      }
    }
    if (options.sight_point_nodes <= 0) continue;
    if (!by_cell_listed) {
      by_cell_listed = true;
      for (const Vec3& q : cluster.sight_points_W) {
        for (std::size_t k : graph.nodesWithin(q, r_max)) by_cell.emplace_back((graph.node(k).p_W - q).norm(), k);
      }
      std::sort(by_cell.begin(), by_cell.end());
      std::vector<std::pair<double, std::size_t>> unique;
      for (const auto& e : by_cell) {
        const bool listed = std::any_of(unique.begin(), unique.end(), [&](const auto& u) { return u.second == e.second; });
        if (!listed) unique.push_back(e);
        if (unique.size() == static_cast<std::size_t>(options.sight_point_nodes)) break;
      }
      by_cell = std::move(unique);
    }
    for (const auto& [unused, k] : by_cell) {
      const Vec3& p_n = graph.node(k).p_W;
      std::vector<std::pair<double, Vec3>> points;
      for (const Vec3& q : cluster.sight_points_W) {
        const double d = (q - p_n).norm();
        if (d <= r_max && inView(p_n, q) == want_in_view) points.emplace_back(d, q);
      }
      std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      for (const auto& [d, q] : points) {
        ++sight_queries;
        if (hasLineOfSight(map, p_n, q, options.sight_radius, 0.0)) {
          pair(k, q, d);
          return;
        }
      }
    }
  }
}

}  // namespace detail

/// One global planning step (III.F, eq. 6):
///  1. pair every cluster C_w with the node n_w within r_max of p_w whose line of sight to p_w
///     (detail::hasLineOfSight) is shortest;
///  2. find l_tot from the current position (joined to its visible nodes) to every n_w;
///  3. choose xi_G = argmax S_w exp(-zeta l_tot); ties go to the earlier cluster in the input.
///     With TargetChoice::Tour, xi_G leads instead to the first cluster of the shortest open tour
///     over the nearest clusters (detail::tourTarget), keeping `committed_W`'s cluster when its
///     tour is within the options' hysteresis.
/// xi_G is a path of straight edges; planGraphFlight refines it into the trajectory to fly
/// (III.H, eq. 10), as it does the loop-closing and return-home paths. The path ends at n_w (the centre itself may lie in unknown space) with the yaw facing p_w.
/// Extension (not in the paper): a cluster that no node sees at its centre is paired through
/// its sight points (FrontierTarget::sight_points_W), and the final yaw faces the point seen.
/// Throws real::Error for invalid options, a non-finite state or committed_W, or a cluster with a non-finite
/// centre or a size that is not > 0.
inline GlobalPlanResult planGlobal(const MapView& map, const PoseGraph& graph, const FlatState& current,
                             const std::vector<FrontierTarget>& clusters,
                             const GlobalPlannerOptions& options = {},
                             const std::optional<Vec3>& committed_W = std::nullopt) {
  options.validate();
  current.validate("planGlobal current");
  if (committed_W) detail::requireFinite(*committed_W, "planGlobal committed_W");
  for (std::size_t w = 0; w < clusters.size(); ++w) {
    const std::string what = "FrontierTarget " + std::to_string(clusters[w].id);
    detail::requireFinite(clusters[w].centre_W, what + " centre_W");
    detail::requirePositive(clusters[w].size, what + " size");
  }
  GlobalPlanResult plan;
  plan.candidates.resize(clusters.size());

  // 1. Pairing (detail::pairCluster).
  std::vector<std::size_t> paired;
  for (std::size_t w = 0; w < clusters.size(); ++w) {
    GlobalCandidate& c = plan.candidates[w];
    c.cluster_id = clusters[w].id;
    detail::pairCluster(map, graph, clusters[w], options, c, plan.sight_queries);
    if (c.status != CandidateStatus::NoNodeInSight) paired.push_back(c.node);
  }

  // 2. Costs from the current position.
  const std::vector<PoseEdge> links = graph.connectPosition(map, current.p_W);
  if (links.empty()) {
    plan.status = GlobalPlanStatus::StartNotConnected;
    return plan;
  }
  std::vector<GraphPath> astar_paths;
  ShortestPathTree tree;
  if (options.search == GlobalSearch::SingleDijkstra) {
    tree = shortestPathTree(graph, current.p_W, links, paired);
  }
  std::size_t best = clusters.size();
  double best_gain = -1.0;
  for (std::size_t w = 0; w < clusters.size(); ++w) {
    GlobalCandidate& c = plan.candidates[w];
    if (c.status == CandidateStatus::NoNodeInSight) continue;
    double cost = std::numeric_limits<double>::infinity();
    if (options.search == GlobalSearch::SingleDijkstra) {
      if (tree.reachable(c.node)) cost = tree.distance(c.node);
    } else {
      const GraphPath p = findPathFrom(graph, current.p_W, links, c.node);
      if (p.status == PathStatus::Found) cost = p.length;
    }
    if (!std::isfinite(cost)) continue;
    c.status = CandidateStatus::Reachable;
    c.path_length = cost;
    c.gain = clusters[w].size * std::exp(-options.zeta * cost);  // eq. 6
    if (c.gain > best_gain) {
      best_gain = c.gain;
      best = w;
    }
  }
  if (best == clusters.size()) {
    plan.status = GlobalPlanStatus::NoReachableCluster;
    return plan;
  }
  const auto reachable = std::count_if(plan.candidates.begin(), plan.candidates.end(), [](const GlobalCandidate& c) {
    return c.status == CandidateStatus::Reachable;
  });
  if (options.choice == TargetChoice::Tour ||
      (options.choice == TargetChoice::GainThenTour && reachable <= options.tour_sites)) {
    best = detail::tourTarget(graph, clusters, options, committed_W, plan);
  }

  // 3. The chosen path xi_G and the yaw that faces the cluster on arrival.
  const std::size_t n_w = plan.candidates[best].node;
  plan.path = options.search == GlobalSearch::SingleDijkstra
                  ? tree.pathTo(graph, n_w)
                  : findPathFrom(graph, current.p_W, links, n_w);
  plan.status = GlobalPlanStatus::Found;
  plan.target_cluster_id = clusters[best].id;
  plan.target_centre_W = clusters[best].centre_W;
  plan.final_yaw = yawFacing(graph.node(n_w).p_W, plan.candidates[best].seen_W, current.yaw);
  return plan;
}

}  // namespace real
