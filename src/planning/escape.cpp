#include "real/planning/escape.hpp"

#include <cmath>
#include <string>

#include "real/core/error.hpp"
#include "real/trajectory/min_snap_segment.hpp"

namespace real {

void EscapeOptions::validate() const {
  detail::requirePositive(max_distance, "EscapeOptions.max_distance");
  detail::requirePositive(step, "EscapeOptions.step");
  detail::require(headings >= 4, "EscapeOptions.headings must be >= 4, got " + std::to_string(headings));
  detail::requirePositive(speed, "EscapeOptions.speed");
}

double clearanceAt(const MapView& map, const Vec3& p_W, double limit) {
  const double res = map.resolution();
  const VoxelIndex lo = map.voxelOf(p_W.array() - limit), hi = map.voxelOf(p_W.array() + limit);
  double best = limit;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex v(x, y, z);
        const Vec3 box_lo = v.cast<double>() * res;
        const double d = detail::distancePointBox(p_W, box_lo, box_lo.array() + res);
        if (d < best && map.occupancy(v) != Occupancy::Free) best = d;
      }
  return best;
}

EscapeResult planEscape(const MapView& map, const FlatState& state, double radius,
                        const EscapeOptions& options) {
  options.validate();
  state.validate("planEscape state");
  detail::requirePositive(radius, "planEscape radius");
  detail::require(isAtRest(state), "planEscape state must be at rest (isAtRest), got speed " +
                                      detail::toString(state.v_W.norm()) + " m/s, acceleration " +
                                      detail::toString(state.a_W.norm()) + " m/s^2, jerk " +
                                      detail::toString(state.j_W.norm()) + " m/s^3");
  EscapeResult out;
  const Vec3& p = state.p_W;
  if (map.isSphereFree(p, radius)) {
    out.status = EscapeStatus::NotNeeded;
    return out;
  }
  out.start_clearance = clearanceAt(map, p, radius);
  // Keep strictly less than the start's clearance so the start itself passes the capsule test.
  const double keep = 0.999 * out.start_clearance;
  if (!(keep > 0.0)) return out;  // the centre's own voxel is not free: no move keeps clearance

  std::vector<Vec3> directions{Vec3::UnitZ(), -Vec3::UnitZ()};
  for (double elevation : {0.0, 0.7853981633974483, -0.7853981633974483}) {
    for (int k = 0; k < options.headings; ++k) {
      const double a = 2.0 * 3.141592653589793 * k / options.headings;
      directions.emplace_back(std::cos(elevation) * std::cos(a), std::cos(elevation) * std::sin(a),
                              std::sin(elevation));
    }
  }
  const auto n_steps = static_cast<int>(std::floor(options.max_distance / options.step + 1e-9));
  for (int i = 1; i <= n_steps; ++i) {
    const double length = i * options.step;
    double best_clearance = -1.0;
    Vec3 best_goal = p;
    for (const Vec3& d : directions) {
      const Vec3 goal = p + length * d;
      // 1 mm beyond the radius, as clearanceRadius: the move ends at the goal up to rounding,
      // and a goal exactly at the radius from a voxel face would end a rounding error inside.
      if (!map.isSphereFree(goal, radius + 1e-3)) continue;
      if (!map.isCapsuleFree(p, goal, keep)) continue;
      const double c = clearanceAt(map, goal, radius + options.max_distance);
      if (c > best_clearance) {
        best_clearance = c;
        best_goal = goal;
      }
    }
    if (best_clearance < 0.0) continue;
    const double duration = restToRestDuration(length, options.speed);
    out.trajectory = Trajectory(restToRestSegment<3>(p, best_goal, duration),
                                YawPlan::fromProfile(PolynomialSegment<1>::constant(
                                    PolynomialSegment<1>::Point::Constant(state.yaw), duration)),
                                state.time);
    out.goal_W = best_goal;
    out.clearance = keep;
    out.status = EscapeStatus::Found;
    return out;
  }
  return out;
}

}  // namespace real
