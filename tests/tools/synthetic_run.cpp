#include "synthetic_run.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <thread>

#include "real-explore/signals.hpp"

#include "real/map/grid_map.hpp"

namespace real::tool::test {
namespace {

constexpr double kRes = 0.3;      // [m] voxel edge, as the paper's OctoMap
constexpr double kSeeing = 2.6;   // [m] how far around the path the map gets known

Aabb box(double x0, double y0, double x1, double y1) {
  Aabb b;
  b.min = Vec3(x0, y0, 0.0);
  b.max = Vec3(x1, y1, 3.0);
  return b;
}

/// Walls of the synthetic maze in V = [0, 24] x [0, 28] x [0, 3].
std::vector<Aabb> walls() {
  return {box(0, 0, 24, 0.3),    box(0, 27.7, 24, 28),    box(0, 0, 0.3, 28),
          box(23.7, 0, 24, 28),  box(0, 5.4, 19, 5.7),    box(5, 12.4, 24, 12.7),
          box(0, 19.4, 19, 19.7)};
}

/// The serpentine route through the corridors.
std::vector<Vec3> route() {
  return {Vec3(2, 2, 1),   Vec3(21.5, 2, 1), Vec3(21.5, 9, 1), Vec3(2.5, 9, 1),
          Vec3(2.5, 16, 1), Vec3(21.5, 16, 1), Vec3(21.5, 23.5, 1), Vec3(2.5, 23.5, 1)};
}

double routeLength(const std::vector<Vec3>& r) {
  double l = 0.0;
  for (std::size_t i = 1; i < r.size(); ++i) l += (r[i] - r[i - 1]).norm();
  return l;
}

Vec3 alongRoute(const std::vector<Vec3>& r, double s) {
  for (std::size_t i = 1; i < r.size(); ++i) {
    const double l = (r[i] - r[i - 1]).norm();
    if (s <= l) return r[i - 1] + (s / l) * (r[i] - r[i - 1]);
    s -= l;
  }
  return r.back();
}

}  // namespace

double syntheticExplorationTime(const std::string& planner, std::uint64_t seed, double v_max) {
  const double planner_cost = planner == "real" ? 0.0 : planner == "real-nolc" ? 8.0 : 40.0;
  return 100.0 + planner_cost + 7.0 * static_cast<double>(seed) + 60.0 / v_max;
}

sim::RunRecord syntheticRun(const RunRequest& req, const ProgressCallback& progress) {
  const double v_max = req.v_max.value_or(1.5);  // runCommand resolves it before calling the loop
  sim::RunRecord r;
  r.planner = req.planner;
  r.world = worldName(req);
  r.seed = req.seed;
  r.v_max = v_max;
  r.bounds = box(0, 0, 24, 28);

  const double t_exp = syntheticExplorationTime(req.planner, req.seed, v_max);
  const bool stuck = req.planner == "nbvp" && req.seed == 2;
  const bool collides = req.planner == "nearest-frontier" && req.seed == 3;
  double t_end = stuck || collides ? 0.6 * t_exp : std::min(t_exp, req.max_time_s);
  r.outcome = stuck ? sim::RunRecord::Outcome::Stuck
              : collides ? sim::RunRecord::Outcome::Collision
              : t_exp > req.max_time_s ? sim::RunRecord::Outcome::Timeout
                                       : sim::RunRecord::Outcome::Complete;
  if (r.outcome == sim::RunRecord::Outcome::Complete) r.exploration_time_s = t_exp;

  const std::vector<Vec3> path = route();
  const double length = routeLength(path), speed = length / t_exp;
  const bool closes_loops = req.planner == "real";
  const double drift_rate = 0.01 + 0.002 * static_cast<double>(req.seed % 5);  // [m per m flown]
  double drift_origin = 0.0, ape_sq = 0.0;
  int n_samples = 0;
  // REAL_SYNTHETIC_PACE: wall seconds per simulated second, so that tests can interrupt a run.
  const char* pace_text = std::getenv("REAL_SYNTHETIC_PACE");
  const double pace = pace_text ? std::atof(pace_text) : 0.0;
  if (pace > 0.0) std::cerr << "synthetic loop: flying" << std::endl;  // a paced run has begun (tests wait for it)
  for (double t = 0.0; t <= t_end + 1e-9; t += 0.5) {
    if (t >= 1.0 && interruptSignal() != 0) {  // one sample at least, and t_end > 0
      r.outcome = sim::RunRecord::Outcome::Interrupted;
      r.exploration_time_s.reset();
      t_end = t - 0.5;
      break;
    }
    if (pace > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(0.5 * pace));
    const double s = std::min(speed * t, length);
    const Vec3 p = alongRoute(path, s), ahead = alongRoute(path, std::min(s + 0.5, length));
    const double yaw = (ahead - p).norm() > 1e-9 ? std::atan2(ahead.y() - p.y(), ahead.x() - p.x()) : 0.0;
    if (closes_loops && (s - drift_origin) > 40.0) {
      drift_origin = s;
      r.loop_closures += 1;
      r.loop_closures_active += 1;  // closed on purpose, as an active loop-closing flight would
      r.loop_closure_points.push_back(p);
      r.events.push_back({t, "loop_closure", "node " + std::to_string(r.loop_closures), p});
    }
    const double e = drift_rate * (s - drift_origin);
    const Vec3 p_est = p + Vec3(e * std::cos(0.05 * s), e * std::sin(0.05 * s), 0.0);
    r.trajectory_gt.push_back({t, p, yaw});
    r.trajectory_est.push_back({t, p_est, yaw + 0.01 * e});
    const double cov = 0.97 * std::pow(s / length, 0.8);
    r.timeline.push_back({t, cov, (p_est - p).norm()});
    ape_sq += (p_est - p).squaredNorm();
    ++n_samples;
    for (const auto& [level, slot] : {std::pair{0.90, &r.t90_s}, std::pair{0.95, &r.t95_s}, std::pair{0.99, &r.t99_s}}) {
      if (!*slot && cov >= level) *slot = t;
    }
    if (progress) progress(Progress{t, cov, "local", speed});
  }
  r.events.insert(r.events.begin(), sim::RunEvent{0.0, "mode", "local, exploring", path.front()});
  r.events.push_back({t_end, "finished", std::string(sim::toString(r.outcome)), r.trajectory_gt.back().p_W});
  r.coverage = r.timeline.back().coverage;
  r.explorable_volume_m3 = 24.0 * 28.0 * 3.0 * 0.9;
  r.explored_volume_m3 = r.coverage * r.explorable_volume_m3;
  r.path_length_m = std::min(speed * t_end, length);
  r.mean_speed_mps = r.path_length_m / t_end;
  r.collisions = collides ? 1 : 0;
  if (!req.perfect_odometry) r.pose_rmse_m = std::sqrt(ape_sq / n_samples);
  for (int i = 0; i < 40; ++i) r.local_planning_ms.push_back(2.0 + 0.1 * i);
  if (closes_loops) r.global_planning_ms = {12.0, 15.0, 30.0};
  r.sim_time_s = t_end;
  r.wall_time_s = 0.05 * t_end;

  for (std::size_t i = 0; i < r.trajectory_est.size(); i += 8) r.graph_nodes.push_back(r.trajectory_est[i].p_W);
  for (std::size_t i = 1; i < r.graph_nodes.size(); ++i) {
    r.graph_edges.emplace_back(static_cast<int>(i - 1), static_cast<int>(i));
  }
  if (r.graph_nodes.size() > 30) r.graph_edges.emplace_back(2, 29);
  if (closes_loops) r.global_paths.push_back({Vec3(21.5, 23.5, 1), Vec3(21.5, 16, 1), Vec3(12, 16, 1)});

  // The map: known within kSeeing of the flown path, walls occupied, the rest free.
  auto map = std::make_shared<GridMap>(r.bounds, kRes);
  const std::vector<Aabb> w = walls();
  for (const auto& pose : r.trajectory_gt) {
    const Vec3& p = pose.p_W;
    const Aabb seen = box(p.x() - kSeeing, p.y() - kSeeing, p.x() + kSeeing, p.y() + kSeeing);
    map->setBox(seen, Occupancy::Free);
  }
  for (const Aabb& wall : w) {
    const VoxelIndex a = map->voxelOf(wall.min), b = map->voxelOf(wall.max - Vec3::Constant(1e-9));
    for (int x = a.x(); x <= b.x(); ++x)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int z = a.z(); z <= b.z(); ++z) {
          const VoxelIndex v(x, y, z);
          if (map->occupancy(v) == Occupancy::Free) map->set(v, Occupancy::Occupied);
        }
  }
  r.map = map;
  return r;
}

}  // namespace real::tool::test
