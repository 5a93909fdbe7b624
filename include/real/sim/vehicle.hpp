#pragma once

#include <functional>
#include <vector>

#include "real/core/types.hpp"

namespace real::sim {

/// How the simulated vehicle follows its reference (docs/simulation.md).
struct VehicleOptions {
  enum class Tracking {
    Exact,         ///< position and velocity are the reference's (a perfect controller)
    FirstOrderLag  ///< position and yaw follow the reference through a first-order lag
  };
  Tracking tracking = Tracking::Exact;
  double time_constant = 0.2;  ///< [s] lag time constant tau (FirstOrderLag only)
  double yaw_rate_max = 1.0;   ///< [rad/s] |yaw rate| limit, psi_dot_max of Table I
  double step = 0.01;          ///< [s] integration step; one recorded state per step

  /// Throws real::Error naming the first bad field.
  void validate() const;
};

/// The true state of the vehicle at one instant (world frame).
struct VehicleState {
  double time = 0.0;        ///< [s]
  Vec3 p_W = Vec3::Zero();  ///< [m]
  Vec3 v_W = Vec3::Zero();  ///< [m/s]
  double yaw = 0.0;         ///< [rad]
  double yaw_rate = 0.0;    ///< [rad/s]
};

/// A point-mass multirotor that follows a flat-output reference r(t) = (p, v, yaw) given as a
/// sampling function, so it does not depend on how the planner represents trajectories.
///
/// Exact: p(t) = r_p(t), v(t) = r_v(t). FirstOrderLag: dp/dt = (r_p - p) / tau, integrated
/// exactly for a reference held over each step, p_{k+1} = r_p(t_{k+1}) + (p_k - r_p(t_{k+1})) e^{-h/tau},
/// with v the step's mean velocity; a ramp at speed v then trails by v h e^{-h/tau} / (1 - e^{-h/tau})
/// (-> v tau as h -> 0). Yaw: each step turns toward r_yaw by the wrapped difference (times
/// 1 - e^{-h/tau} under the lag), clamped to yaw_rate_max * h.
class Vehicle {
 public:
  using Reference = std::function<FlatState(double t)>;

  /// Starts hovering at `start` (its time, position and yaw are used). Throws real::Error on
  /// bad options or a non-finite start.
  explicit Vehicle(const VehicleState& start, const VehicleOptions& options = {});

  /// Follows `reference` from now on (the planner replanned). An empty function hovers.
  void follow(Reference reference);
  /// Holds the current position and yaw.
  void hover();
  /// The vehicle's pose in its frame is now (p_W, yaw) without it having moved: the frame it
  /// is expressed in moved (a new pose estimate, a loop correction). Time, velocity, reference
  /// and pathLength() are kept. Throws real::Error on a non-finite pose.
  void relocate(const Vec3& p_W, double yaw);

  /// Integrates to time `t` (>= time()) in steps of options().step (the last one shorter)
  /// and appends the state after each step to `trace` when given. Throws real::Error when t
  /// lies in the past or the reference returns a non-finite state (the vehicle is unchanged).
  void advanceTo(double t, std::vector<VehicleState>* trace = nullptr);

  const VehicleState& state() const { return state_; }
  double time() const { return state_.time; }
  const VehicleOptions& options() const { return options_; }
  /// [m] length of the flown polyline (sum of the steps' displacements).
  double pathLength() const { return path_length_; }
  /// [m/s] pathLength() / time flown since the start (0 before any time passes).
  double meanSpeed() const;

 private:
  VehicleState step(const VehicleState& from, double h) const;

  VehicleOptions options_;
  VehicleState state_;
  double start_time_ = 0.0;
  double path_length_ = 0.0;
  Reference reference_;
};

}  // namespace real::sim
