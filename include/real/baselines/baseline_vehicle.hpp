#pragma once

#include <optional>
#include <string>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/map_view.hpp"
#include "real/map/occupancy_map.hpp"
#include "real/planning/trajectory_check.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// The vehicle, sensor and map that the baseline planners (docs/baselines.md) share with REAL's
/// Explorer. A comparison sets them from the same values as ExplorerOptions, so that two runs
/// differ in their planning only. The safety rule is REAL's too: every trajectory handed out
/// keeps vehicle_radius from occupied and unknown space (isTrajectoryClear).
struct BaselineVehicle {
  Aabb bounds;                     ///< [m] the exploration volume V (required)
  double v_max = 1.5;              ///< [m/s] speed limit
  double yaw_rate_max = 1.0;       ///< [rad/s] yaw-rate limit
  double vehicle_radius = 0.4;     ///< [m] clearance kept by every trajectory
  double max_range = 6.0;          ///< [m] r_max of the sensor (and the map's insertion range)
  double trajectory_length = 2.5;  ///< [m] l_traj: also the longest braking distance
  double resolution = 0.3;         ///< [m] voxel edge
  /// The depth camera (optical frame C, depth_image.hpp), mounted looking forward (cameraPoseFromBody).
  PinholeCamera camera = PinholeCamera::fromFov(1.5707963267948966, 1.1780972450961724, 160, 120, 6.0);
  OccupancyMapOptions map;         ///< bounds, resolution and max_range are overwritten
  /// [m] take-off ball declared free at the first plan; unset = 2 vehicle_radius (StartupOptions).
  std::optional<double> startup_free_radius;
  double spin_angle = 6.283185307179586;  ///< [rad] turn in place before the first flight
  double check_period = 0.5;              ///< [s] re-check period of the trajectory being flown
  /// [m] arc length between safety samples. Finer than REAL's 0.1 m: the samples' balls are
  /// vehicle_radius + ~spacing / 2, and a vehicle that stopped 0.45 m from a wall it has only
  /// just seen could not leave with 0.1 m (the same rule, with less conservatism).
  double sample_spacing = 0.02;
  /// [m/s^2] peak acceleration of a straight rest-to-rest leg (straightFlight): a leg takes
  /// the longest of the time that peaks at v_max, at this, and its yaw turn. REAL's
  /// stop-and-go legs keep the same default (GraphFlightOptions::leg_acceleration_max); timed
  /// by v_max alone with a 0.1 s floor, a 5 cm leg peaked at 38 m/s^2.
  double leg_acceleration_max = 4.0;

  /// The map options with bounds, resolution and max_range written in.
  OccupancyMapOptions mapOptions() const;
  /// [m] radius of the ball that a sample point must have free so that the tube of
  /// vehicle_radius around a curve sampled every sample_spacing is free (isTrajectoryClear's).
  double sampleClearance() const { return clearanceRadius(vehicle_radius, sample_spacing); }

  /// Throws real::Error naming `what`.field and the bad value.
  void validate(const std::string& what) const;
};

/// The rest-to-rest flight along the straight segment a_W -> b_W: a minimum-snap segment with
/// zero v, a, j at both ends stays on the segment, so it is exactly as clear as the segment.
/// Yaw turns smoothly from yaw_a to yaw_b over the same time. The duration is the longest of
/// restToRestDuration(|b - a|, v_max, leg_acceleration_max) (speed peaks at v_max at most,
/// acceleration at leg_acceleration_max at most), the yaw turn's smoothYawDuration, and 0.1 s.
Trajectory straightFlight(const Vec3& a_W, double yaw_a, const Vec3& b_W, double yaw_b, double time,
                          double v_max, double yaw_rate_max, double leg_acceleration_max);

/// [rad/s] Largest |yaw rate| of `trajectory` at samples every `dt` [s], ignoring instants with a
/// horizontal speed below `min_speed` [m/s] (a heading that follows the velocity swings fast
/// as a vehicle starts or stops, over millimetres).
double peakYawRate(const Trajectory& trajectory, double dt, double min_speed);

/// Why smoothFlight returned no trajectory.
enum class SmoothFlightStatus { Found, PathBlocked, RepairFailed, NotClear, AlreadyThere };

/// The value's name, e.g. "found" (static storage).
inline const char* toString(SmoothFlightStatus value) {
  switch (value) {
    case SmoothFlightStatus::Found: return "found";
    case SmoothFlightStatus::PathBlocked: return "path-blocked";
    case SmoothFlightStatus::RepairFailed: return "repair-failed";
    case SmoothFlightStatus::NotClear: return "not-clear";
    case SmoothFlightStatus::AlreadyThere: return "already-there";
  }
  return "unknown";
}

struct SmoothFlightResult {
  SmoothFlightStatus status = SmoothFlightStatus::NotClear;
  Trajectory trajectory;  ///< empty unless Ok
};

/// The minimum-snap trajectory (eq. 10, refineTrajectory) from the state `start` through the
/// straight, clear path start.p_W -> waypoints_W, to rest at the last waypoint, then turned in
/// place to `final_yaw`. The heading follows the velocity; where that turns faster than
/// yaw_rate_max the whole trajectory is re-solved slower (speed scaled by limit / peak, at most
/// halved per attempt, four times; still too fast is RepairFailed), so the vehicle limits hold. The result is checked with isTrajectoryClear.
SmoothFlightResult smoothFlight(const MapView& map, const FlatState& start, const std::vector<Vec3>& waypoints_W,
                          double final_yaw, const BaselineVehicle& vehicle);

/// A stop from `start` (planBraking within trajectory_length) if it is clear; nullopt otherwise.
/// At rest: a short hover.
std::optional<Trajectory> clearBrake(const MapView& map, const FlatState& start, const BaselineVehicle& vehicle);

}  // namespace real
