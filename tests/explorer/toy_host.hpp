#pragma once
// A tiny host for Explorer tests: axis-aligned boxes ray-cast by hand as the depth sensor, and
// a vehicle that flies the Explorer's trajectory exactly. Records every plan() outcome.

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>
#include <real/explorer.hpp>

namespace real::test {

struct Box {
  Vec3 lo, hi;
};

/// A world of solid boxes inside a room whose walls are the faces of `room` seen from inside.
struct ToyWorld {
  Aabb room;
  std::vector<Box> solids;

  /// Distance along the unit ray d from o to the first surface.
  double cast(const Vec3& o, const Vec3& d) const {
    double best = std::numeric_limits<double>::infinity();
    const auto slab = [&](const Vec3& lo, const Vec3& hi, double& t0, double& t1) {
      t0 = -std::numeric_limits<double>::infinity();
      t1 = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        const double inv = 1.0 / d(a);
        double ta = (lo(a) - o(a)) * inv, tb = (hi(a) - o(a)) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      return t0 <= t1;
    };
    double t0, t1;
    if (slab(room.min, room.max, t0, t1) && t1 > 0) best = t1;
    for (const Box& b : solids) {
      if (slab(b.lo, b.hi, t0, t1) && t0 > 1e-9) best = std::min(best, t0);
    }
    return best;
  }

  DepthImage render(const PinholeCamera& cam, const Eigen::Isometry3d& T_WC) const {
    DepthImage img(cam.width, cam.height);
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const Vec3 ray_C = cam.ray(u, v);
        const double dist = cast(T_WC.translation(), T_WC.linear() * ray_C.normalized());
        if (dist < cam.max_range) img.at(u, v) = static_cast<float>(dist / ray_C.norm());
      }
    }
    return img;
  }

  /// Distance from p to the nearest surface (room walls or a solid).
  double clearance(const Vec3& p) const {
    double d = std::min((p - room.min).minCoeff(), (room.max - p).minCoeff());
    for (const Box& b : solids) d = std::min(d, detail::distancePointBox(p, b.lo, b.hi));
    return d;
  }
};

/// Explorer options for toy worlds: v_max 1 m/s and a small image (the paper's field of view)
/// keep the tests fast.
inline ExplorerOptions toyOptions(const Aabb& bounds) {
  ExplorerOptions o;
  o.bounds = bounds;
  o.v_max = 1.0;
  o.camera = PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 48, 36, 6.0);
  o.map.clear_no_return = true;  // the toy sensor has no return only when nothing is in range
  return o;
}

inline FlatState restAt(const Vec3& p, double yaw = 0.0) {
  FlatState s;
  s.p_W = p;
  s.yaw = yaw;
  return s;
}

struct PlanRecord {
  double t = 0.0;
  PlanResult result;
  FlatState state;
  Trajectory trajectory;  ///< the trajectory handed out (empty unless NewTrajectory)
  Trajectory previous;    ///< the one flown until then (empty unless NewTrajectory)
};

/// Flies the Explorer in `world` from `start` until it finishes or `max_time` passes.
struct ToyHost {
  ToyHost(const ToyWorld& w, Explorer& e) : world(w), explorer(e) {}

  const ToyWorld& world;
  Explorer& explorer;
  std::vector<PlanRecord> plans;
  std::vector<FlatState> flown;  ///< every controller step
  double min_clearance = std::numeric_limits<double>::infinity();
  bool finished = false;
  /// Called right after each plan(), while the map is as the Explorer planned on it.
  std::function<void(const PlanRecord&)> on_plan;
  /// Called on the state just before each plan() (e.g. to report a measured v, a that differ
  /// from the trajectory's, as a host's estimator may).
  std::function<void(FlatState&)> before_plan;
  /// Call plan() at every controller step, not only when next_plan_time is reached (a host on
  /// its own clock; calling early is allowed).
  bool plan_every_step = false;

  void run(FlatState state, double max_time, double dt = 0.05) {
    double next_plan = state.time;
    int frames = 0;
    const double t0 = state.time;
    for (double t = t0; t < t0 + max_time; t += dt) {
      if (frames <= static_cast<int>((t - t0) * 10.0 + 1e-9)) {
        const Eigen::Isometry3d T_WC = cameraPoseFromBody(state.p_W, state.yaw);
        explorer.integrate(world.render(explorer.options().camera, T_WC), T_WC, t);
        ++frames;
      }
      if (plan_every_step || t >= next_plan - 1e-9) {
        state.time = t;
        if (before_plan) before_plan(state);
        const Trajectory previous = explorer.trajectory();
        const PlanResult r = explorer.plan(state);
        PlanRecord record;
        record.t = t;
        record.result = r;
        record.state = state;
        if (r.status == PlanStatus::NewTrajectory) {
          record.trajectory = explorer.trajectory();
          record.previous = previous;
        }
        if (on_plan) on_plan(record);
        plans.push_back(std::move(record));
        next_plan = r.next_plan_time;
        if (r.status == PlanStatus::Finished) {
          finished = true;
          return;
        }
      }
      state = explorer.trajectory().sample(t + dt);
      flown.push_back(state);
      min_clearance = std::min(min_clearance, world.clearance(state.p_W));
    }
  }

  bool sawMode(ExplorerMode m) const {
    return std::any_of(plans.begin(), plans.end(), [m](const PlanRecord& p) { return p.result.mode == m; });
  }
  bool sawTrigger(Trigger tr) const {
    return std::any_of(plans.begin(), plans.end(), [tr](const PlanRecord& p) { return p.result.trigger == tr; });
  }
};

/// The flights (graph paths) of a run by how they ended, for each mode they were flown in.
struct FlightEnds {
  int arrived = 0;   ///< flown to the end: the first plan at or after its end time is the arrival
  int replaced = 0;  ///< a new trajectory (an abort, a new global plan) came before its end
};

/// Sorts every flight of `host`'s run by how it ended, and checks PlanResult::goal_reached
/// against it: set at each arrival, on no other plan. Returns the counts of `mode`'s flights.
inline FlightEnds checkGoalReached(const ToyHost& host, ExplorerMode mode) {
  FlightEnds ends;
  std::vector<bool> arrival(host.plans.size(), false);
  for (std::size_t start = 0; start < host.plans.size(); ++start) {
    const PlanRecord& flight = host.plans[start];
    if (flight.result.graph_path_W.empty()) continue;
    const double end_time = flight.trajectory.endTime();
    std::size_t k = start + 1;
    bool replaced = false;
    for (; k < host.plans.size() && host.plans[k].t < end_time - 1e-9 && !replaced; ++k) {
      replaced = host.plans[k].result.status == PlanStatus::NewTrajectory;
    }
    if (!replaced && k == host.plans.size()) continue;  // the run ended during the flight
    if (!replaced) arrival[k] = true;
    if (flight.result.mode == mode) ++(replaced ? ends.replaced : ends.arrived);
  }
  for (std::size_t k = 0; k < host.plans.size(); ++k) {
    UNSCOPED_INFO("plan " << k << " at t " << host.plans[k].t << ": " << toString(host.plans[k].result.mode) << ", "
                          << toString(host.plans[k].result.trigger));
    CHECK(host.plans[k].result.goal_reached == arrival[k]);
  }
  return ends;
}

}  // namespace real::test
