#include "real/baselines/baseline_vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "real/planning/trajectory_check.hpp"
#include "real/trajectory/braking.hpp"
#include "real/trajectory/min_snap_segment.hpp"
#include "real/trajectory/refinement.hpp"

namespace real {

OccupancyMapOptions BaselineVehicle::mapOptions() const {
  OccupancyMapOptions o = map;
  o.bounds = bounds;
  o.resolution = resolution;
  o.max_range = max_range;
  return o;
}

void BaselineVehicle::validate(const std::string& what) const {
  bounds.validate(what + ".bounds");
  detail::requirePositive(v_max, what + ".v_max");
  detail::requirePositive(yaw_rate_max, what + ".yaw_rate_max");
  detail::requirePositive(vehicle_radius, what + ".vehicle_radius");
  detail::requirePositive(max_range, what + ".max_range");
  detail::requirePositive(trajectory_length, what + ".trajectory_length");
  detail::requirePositive(resolution, what + ".resolution");
  camera.validate();
  if (startup_free_radius) detail::requireNonNegative(*startup_free_radius, what + ".startup_free_radius");
  detail::requireNonNegative(spin_angle, what + ".spin_angle");
  detail::requirePositive(check_period, what + ".check_period");
  detail::requirePositive(sample_spacing, what + ".sample_spacing");
  detail::requirePositive(leg_acceleration_max, what + ".leg_acceleration_max");
  detail::require(sample_spacing <= vehicle_radius,
                  what + ".sample_spacing must be <= vehicle_radius, got " + detail::toString(sample_spacing));
  // Passed on to RefinementOptions (refineThrough), whose cap it must meet; named here so the
  // message names the field the user set.
  detail::require(sample_spacing <= 0.3, what + ".sample_spacing must be <= 0.3 (RefinementOptions' cap, the 0.3 m voxel of Table I), got " +
                                             detail::toString(sample_spacing));
  mapOptions().validate();
}

Trajectory straightFlight(const Vec3& a_W, double yaw_a, const Vec3& b_W, double yaw_b, double time,
                          double v_max, double yaw_rate_max, double leg_acceleration_max) {
  const double length = (b_W - a_W).norm();
  const double T = std::max({restToRestDuration(length, v_max, leg_acceleration_max),
                             smoothYawDuration(yaw_a, yaw_b, yaw_rate_max), 0.1});
  return Trajectory(restToRestSegment<3>(a_W, b_W, T), YawPlan::fromProfile(smoothYaw(yaw_a, yaw_b, T)), time);
}

double peakYawRate(const Trajectory& trajectory, double dt, double min_speed) {
  double peak = 0.0;
  for (double t = trajectory.startTime(); t <= trajectory.endTime(); t += dt) {
    const FlatState s = trajectory.sample(t);
    if (std::hypot(s.v_W.x(), s.v_W.y()) < min_speed) continue;
    peak = std::max(peak, std::abs(s.yaw_rate));
  }
  return peak;
}

SmoothFlightResult smoothFlight(const MapView& map, const FlatState& start, const std::vector<Vec3>& waypoints_W,
                          double final_yaw, const BaselineVehicle& vehicle) {
  SmoothFlightResult out;
  // Points within 1 cm of the previous one (the start itself, usually) would make segments of
  // microseconds whose boundary solve loses the end state to rounding: drop them.
  std::vector<Vec3> points;
  for (const Vec3& w : waypoints_W) {
    if ((w - (points.empty() ? start.p_W : points.back())).norm() >= 0.01) points.push_back(w);
  }
  if (points.empty()) {
    out.status = SmoothFlightStatus::AlreadyThere;
    return out;
  }
  if ((points.back() - waypoints_W.back()).norm() > 0.0) points.back() = waypoints_W.back();
  const double ball = vehicle.sampleClearance();
  const PointPredicate clear = [&](const Vec3& p) { return map.isSphereFree(p, ball); };
  RefinementOptions ro;
  ro.v_max = vehicle.v_max;
  ro.sample_spacing = vehicle.sample_spacing;
  for (int attempt = 0; attempt < 5; ++attempt) {
    const RefinementResult r = refineTrajectory(start, points, std::nullopt, clear, ro);
    if (r.status == RefinementStatus::AlreadyThere) {
      out.status = SmoothFlightStatus::AlreadyThere;
      return out;
    }
    if (r.status == RefinementStatus::PathBlocked) {
      out.status = SmoothFlightStatus::PathBlocked;
      return out;
    }
    if (r.status != RefinementStatus::Found) {
      out.status = SmoothFlightStatus::RepairFailed;
      return out;
    }
    const double peak = peakYawRate(r.trajectory, 0.02, 0.1 * vehicle.v_max);
    if (peak > vehicle.yaw_rate_max * 1.02) {
      // At most halve the speed per attempt: a heading that swings at a near-stop would
      // otherwise slow the flight to hours (and its samples past any memory).
      if (attempt == 4) {
        out.status = SmoothFlightStatus::RepairFailed;
        return out;
      }
      ro.v_max *= std::max(0.5, 0.95 * vehicle.yaw_rate_max / peak);
      continue;
    }
    Trajectory t = r.trajectory;
    t.appendYawTurn(final_yaw, vehicle.yaw_rate_max);
    if (!isTrajectoryClear(map, t, vehicle.vehicle_radius, vehicle.sample_spacing)) return out;
    out.status = SmoothFlightStatus::Found;
    out.trajectory = std::move(t);
    return out;
  }
  return out;
}

std::optional<Trajectory> clearBrake(const MapView& map, const FlatState& start, const BaselineVehicle& vehicle) {
  BrakingOptions braking;
  braking.sample_spacing = vehicle.sample_spacing;
  return clearBrake(map, start, vehicle.trajectory_length, vehicle.vehicle_radius, vehicle.sample_spacing, braking);
}

}  // namespace real
