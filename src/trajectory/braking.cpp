#include "real/trajectory/braking.hpp"

#include <algorithm>
#include <cmath>

#include "real/trajectory/min_snap_segment.hpp"

namespace real {

void BrakingOptions::validate() const {
  detail::requirePositive(deceleration, "BrakingOptions.deceleration");
  detail::requirePositive(min_duration, "BrakingOptions.min_duration");
  detail::requirePositive(sample_spacing, "BrakingOptions.sample_spacing");
}

BrakingResult planBraking(const FlatState& start, double max_distance, const BrakingOptions& options) {
  start.validate("planBraking start");
  detail::requireNonNegative(max_distance, "planBraking max_distance");
  options.validate();
  const double speed = start.v_W.norm();
  const Vec3 u = speed > 1e-9 ? Vec3(start.v_W / speed) : Vec3::Zero();
  const double s_nominal = std::min(speed * speed / (2.0 * options.deceleration), max_distance);
  BoundaryState<3> b0;
  b0 << start.p_W.transpose(), start.v_W.transpose(), start.a_W.transpose(), start.j_W.transpose();
  BrakingResult result;
  for (double s_factor : {1.0, 0.5, 0.25}) {
    const double s = s_factor * s_nominal;
    const double T_nominal = std::max(speed > 1e-9 ? 2.0 * s / speed : 0.0, options.min_duration);
    for (double t_factor : {1.0, 0.75, 0.5}) {
      const double T = std::max(t_factor * T_nominal, 0.5 * options.min_duration);
      BoundaryState<3> b1 = BoundaryState<3>::Zero();
      b1.row(0) = (start.p_W + s * u).transpose();
      const auto seg = minSnapSegment<3>(b0, b1, T);
      Trajectory traj(seg, YawPlan::fromProfile(smoothYaw(start.yaw, start.yaw + 0.5 * start.yaw_rate * T, T, start.yaw_rate)),
                      start.time);
      PathSamples samples = traj.samplePoints(options.sample_spacing);
      const bool inside = std::all_of(samples.points_W.begin(), samples.points_W.end(),
                                      [&](const Vec3& p) { return (p - start.p_W).norm() <= max_distance; });
      if (!inside) continue;
      result.status = BrakingStatus::Found;
      result.trajectory = std::move(traj);
      result.samples = std::move(samples);
      result.stop_distance = s;
      return result;
    }
  }
  return result;
}

}  // namespace real
