#pragma once
// What both baseline agents share: REAL's map, sensor, start-up rule and safety rule.

#include <optional>
#include <string>

#include "real/baselines/baseline_vehicle.hpp"
#include "real/map/occupancy_map.hpp"
#include "real/planning/escape.hpp"
#include "real/planning/trajectory_check.hpp"
#include "real/sim/agent.hpp"

namespace real::sim::detail {

class BaselineAgent : public Agent {
 public:
  explicit BaselineAgent(const BaselineVehicle& vehicle) : vehicle_(vehicle), map_(vehicle.mapOptions()) {}

  void integrate(const DepthImage& image, const Eigen::Isometry3d& T_WC, double /*time*/) override {
    onInsert(map_.insertDepthImage(image, vehicle_.camera, T_WC));
  }
  const Trajectory& trajectory() const override { return trajectory_; }
  /// The baselines keep no past poses: the next plan() starts over from the corrected state
  /// (takeCorrection()).
  void correctPoses(const PoseUpdate& /*update*/) override { corrected_ = true; }
  const MapView& map() const override { return map_; }
  void saveMap(const std::string& path) const override { map_.save(path); }

 protected:
  /// Every change of the map (frames and the take-off ball).
  virtual void onInsert(const InsertResult& /*inserted*/) {}

  /// The first plan, as REAL's Explorer begins (StartupOptions): the take-off ball is declared
  /// free and the vehicle turns in place. Returns false when there is no turn to make.
  bool startup(const FlatState& s) {
    started_ = true;
    const double r0 = vehicle_.startup_free_radius.value_or(2.0 * vehicle_.vehicle_radius);
    if (r0 > 0.0) onInsert(map_.setFreeSphere(s.p_W, r0));
    real::detail::require(map_.isSphereFree(s.p_W, vehicle_.vehicle_radius),
                          name() + " start " + real::detail::toString(s.p_W) +
                              " is inside an obstacle or outside the exploration volume");
    if (!(vehicle_.spin_angle > 0.0) || !isAtRest(s)) return false;
    trajectory_ = Trajectory::spin(s.p_W, s.yaw, vehicle_.spin_angle, vehicle_.yaw_rate_max, s.time, 0.1);
    return true;
  }

  static AgentStep step(const std::string& mode, double next_plan_time, const std::string& trigger = "") {
    AgentStep st;
    st.mode = mode;
    st.next_plan_time = next_plan_time;
    st.trigger = trigger;
    return st;
  }

  /// True when the part of the trajectory still to fly from `time` is clear in today's map.
  bool restClear(double time) const {
    if (trajectory_.empty()) return false;
    if (time >= trajectory_.endTime() - 1e-9) {
      return map_.isSphereFree(trajectory_.sample(time).p_W, vehicle_.vehicle_radius);
    }
    return isTrajectoryClear(map_, trajectory_.from(time), vehicle_.vehicle_radius, vehicle_.sample_spacing);
  }

  /// True once after correctPoses(): the trajectory is in the old frame and must be replaced
  /// by one from the state plan() is given.
  bool takeCorrection() {
    const bool c = corrected_;
    corrected_ = false;
    return c;
  }

  /// After a pose correction: when the rest of the trajectory is a turn in place (the startup
  /// spin, an arrival sweep, a look-around), turns the angle it had left from the corrected
  /// pose s (the vehicle did not move, only its coordinates did), so the agent's phase stays
  /// true, and returns true. Abandoning the turn instead made the nearest-frontier baseline
  /// re-sweep the same spot after every closure its sweeps caused. False for any other
  /// trajectory: that one must be replanned.
  bool continueTurnAfterCorrection(const FlatState& s) {
    if (trajectory_.empty() || s.time >= trajectory_.endTime() - 1e-9) return false;
    const Vec3 p0 = trajectory_.sample(s.time).p_W;
    const double dt = 0.01;  // [s] yaw-rate integration step (the turn is smooth, a few seconds long)
    double left = 0.0;
    for (double t = s.time; t < trajectory_.endTime(); t += dt) {
      const FlatState a = trajectory_.sample(t);
      if ((a.p_W - p0).norm() > 1e-6) return false;
      left += a.yaw_rate * std::min(dt, trajectory_.endTime() - t);
    }
    trajectory_ = std::abs(left) > 1e-3 ? Trajectory::spin(s.p_W, s.yaw, left, vehicle_.yaw_rate_max, s.time, 0.1)
                                        : Trajectory::hover(s.p_W, s.yaw, s.time);
    if (trajectory_.empty()) trajectory_ = Trajectory::hover(s.p_W, s.yaw, s.time);
    return true;
  }

  /// REAL's escape move (planEscape; a recovery the Explorer shares, in neither baseline's
  /// paper) from a rest state whose vehicle ball is not free in the map. A loop correction can
  /// put the position where the map, built in the old frame, holds occupied or unknown voxels
  /// (or next to V's faces); no edge or path can start there, and turning in place for good
  /// was all the baselines did (nearest-frontier sat 763 s of a 1200 s small_maze run so, and
  /// each turn's closures moved it further up). The move keeps the clearance it starts with and
  /// ends where the full radius is free. nullopt when the ball is free or no such move exists.
  std::optional<Trajectory> escape(const FlatState& s) const {
    if (!isAtRest(s) || map_.isSphereFree(s.p_W, vehicle_.vehicle_radius)) return std::nullopt;
    const EscapeResult e = planEscape(map_, s, vehicle_.vehicle_radius);
    if (e.status != EscapeStatus::Found) return std::nullopt;
    return e.trajectory;
  }

  BaselineVehicle vehicle_;
  OccupancyMap map_;
  Trajectory trajectory_;
  bool started_ = false;
  bool corrected_ = false;
};

}  // namespace real::sim::detail
