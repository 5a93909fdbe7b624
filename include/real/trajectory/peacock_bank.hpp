#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "real/core/types.hpp"
#include "real/trajectory/polynomial.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// Options of the Peacock trajectory bank (section III.D, eq. 4; defaults from Table I).
///
/// Default grid and why. A first step flies T = l_traj / v_max = 1.67 s and its heading follows
/// the velocity (eq. 4); the velocity heading of a minimum-snap step that turns by psi_j peaks
/// at about 3 psi_j / T (1.05 rad/s for psi_j = 0.35 rad at the defaults), so psi_dot_max =
/// 1.0 rad/s limits the fan to |psi_j| <= 0.30 rad (validate() checks the outermost step). That
/// is well inside the 90 deg horizontal FoV (+-0.785 rad): every first-step end lies in the
/// frustum the camera has just observed. Pitch spans +-0.30 rad, inside the +-0.589 rad of the
/// 67.5 deg vertical FoV. Grid: 5 pitch x 7 yaw first steps (end points 0.25 m apart
/// horizontally, 0.37 m vertically at l_traj = 2.5 m) and 5 second-step yaws over +-0.30 rad,
/// the turn the next first step can make: 35 first and 175 second steps.
///
/// Speed bound. A first step that bends covers more than its chord l_traj in
/// T = l_traj / v_max with v_max at both ends, so its minimum-snap speed must peak above v_max
/// mid-step: 1.09 v_max at the default corner entries, 1.21 from the end of a pitched step and
/// 1.30 from mid-step (placeFrom). With max_duration_stretch > 1 (default 1.5) each first
/// step therefore gets its own duration: the
/// shortest (to 0.1 % of T0, regula falsi) in [T0, max_duration_stretch T0] whose speed
/// bound is <= max_speed_ratio v_max, T0 being T (place) or T' (placeFrom). The end states
/// are unchanged, so every step still starts and ends at the paper's maximum speed; only its
/// middle slows down (to 0.95 v_max at the default corners). A step still too fast at the
/// longest stretch (e.g. a start still accelerating hard) is marked, firstStepWithinSpeedBound()
/// false, and is the slowest of the durations tried (never faster than the unstretched step).
/// The Explorer flies only unmarked steps (it brakes to rest first when every clear entry is
/// marked, docs/architecture.md). From a start already about as fast as the bound (a
/// graph flight keeps up to speed_factor v_max) the bound is |v_start| + 0.01 m/s
/// (speedLimitFrom): a step may not speed up. Second steps keep T: they are only
/// collision-checked, never flown.
///
/// Sample spacing. Segments are sampled uniformly in time with at most `sample_spacing` of arc
/// length between consecutive samples (a rigorous bound, detail/uniform_sampling.hpp). A planner checking balls of radius r + gap / 2 at the samples covers the whole tube
/// of radius r, so no voxel between samples is missed; the default 0.1 m is a third of the
/// 0.3 m voxel of Table I.
/// How PeacockBank::placeFrom() turns the camera during a first step.
enum class HeadingMode {
  /// The paper's eq. 4: the yaw follows the velocity heading (a start that does not yet gets
  /// the smoothYaw profile to the end heading). A step's turn is then limited by
  /// yaw_rate_max, which limits the fan (validate()).
  FollowVelocity,
  /// The yaw is its own profile (leadYaw): from the start's yaw and yaw rate it turns towards
  /// the step's end heading as far as yaw_rate_max and yaw_acceleration_max allow, so the
  /// camera leads into a turn instead of being dragged by the velocity. The fan is no longer
  /// limited by the yaw rate, only by the FoV, and is centred on the velocity heading once
  /// the start moves at least follow_heading_min_speed (on the yaw below that).
  Lead,
};

/// The value's name, "follow-velocity" or "lead" (static storage).
inline const char* toString(HeadingMode value) {
  switch (value) {
    case HeadingMode::FollowVelocity: return "follow-velocity";
    case HeadingMode::Lead: return "lead";
  }
  return "unknown";
}

struct PeacockOptions {
  double v_max = 1.5;              ///< [m/s] speed at both ends of every segment (Table I)
  double trajectory_length = 2.5;  ///< [m] l_traj, chord of each step; T = l_traj / v_max
  int pitch_samples = 5;           ///< number of first-step pitches theta_i
  double pitch_spread = 0.30;      ///< [rad] theta_i spans [-spread, +spread] (0 when 1 sample)
  int yaw_samples = 7;             ///< number of first-step yaws psi_j (relative to heading)
  double yaw_spread = 0.30;        ///< [rad] psi_j spans [-spread, +spread]
  int second_yaw_samples = 5;      ///< number of second-step yaws psi_bar_b
  double second_yaw_spread = 0.30; ///< [rad] psi_bar_b spans [-spread, +spread] about the end heading
  double sample_spacing = 0.1;     ///< [m] largest arc length between consecutive collision samples
  /// [-] every first step keeps |v| <= max_speed_ratio v_max (a rigorous bound, see above); > 1
  double max_speed_ratio = 1.02;
  /// [-] longest stretch of a first step's duration for the speed bound; >= 1 (1: off, every
  /// first step over T or T'). 1.5 bounds every start measured: rest, cruise, the end or
  /// middle of any first step (the most needed was 1.28 T).
  double max_duration_stretch = 1.5;
  double yaw_rate_max = 1.0;       ///< [rad/s] psi_dot_max (Table I)
  HeadingMode heading = HeadingMode::FollowVelocity;  ///< placeFrom()'s yaw (see HeadingMode)
  /// [rad/s^2] yaw acceleration limit of the Lead profile (the hover turn's, 3.75 rad/s^2)
  double yaw_acceleration_max = 3.75;
  /// [-] end heading of first step (i, j) as a multiple of its chord yaw psi_j, in [1, 2].
  /// Eq. 4 fixes the end point (chord yaw psi_j) and |v| = v_max there, not the direction of
  /// the end velocity. 1: along the chord (the heading overshoots mid-step and comes back, so
  /// the net turn is psi_j at a peak yaw rate of ~3 psi_j / T). 2: tangent of the circular arc
  /// through the end point (the heading turns 2 psi_j at a nearly constant ~2 psi_j / T).
  /// Second steps use the same ratio about the first step's end heading.
  double end_yaw_ratio = 1.0;
  double fov_horizontal = 1.5707963267948966;  ///< [rad] camera FoV, 90 deg (Table I)
  double fov_vertical = 1.1780972450961724;    ///< [rad] camera FoV, 67.5 deg (Table I)
  /// placeFrom(): the yaw follows the velocity when the start moves at least this fast [m/s]
  /// horizontally with its yaw within follow_heading_tolerance [rad] of the velocity heading.
  double follow_heading_min_speed = 0.75;
  double follow_heading_tolerance = 0.05;

  /// Throws real::Error naming the field and value: counts >= 1, lengths and speeds > 0,
  /// spreads >= 0 and inside half the FoV, sample_spacing <= 0.3 m (Table I voxel),
  /// max_speed_ratio > 1, max_duration_stretch >= 1, yaw_acceleration_max > 0, and (heading
  /// FollowVelocity only) the outermost first step's velocity-heading yaw rate at T <=
  /// yaw_rate_max.
  void validate() const;

  /// [rad/s] The peak velocity-heading yaw rate of the outermost first step over T (the one that
  /// turns fastest: the rate grows with |psi| and |theta|), which validate() holds to
  /// yaw_rate_max. Requires v_max and trajectory_length > 0 and finite spreads.
  double outermostYawRate() const;

  /// [m/s] The first steps' speed bound from a start at `start_speed`:
  /// max(max_speed_ratio v_max, start_speed + 0.01 m/s). The 0.01 m/s absorbs the rigorous
  /// bound's slack at t = 0 (<= 7.2e-3 m/s measured, peacock_bank.cpp), so a start faster than
  /// the bound can still be flown, just not sped up.
  double speedLimitFrom(double start_speed) const {
    return std::max(max_speed_ratio * v_max, start_speed + 0.01);
  }

  /// [s] T = l_traj / v_max: the second steps' duration and the first steps' before stretching.
  double stepDuration() const { return trajectory_length / v_max; }
};

class PlacedPeacockBank;

/// The Peacock trajectory bank (eq. 4), computed once in the body frame B: origin at the
/// vehicle, x along its heading, z up (B is the yaw-only frame; roll and pitch of the airframe
/// play no part). First step (i, j): from the origin at v_max along +x with zero
/// acceleration and jerk, to l_traj d(theta_i, psi_j) at v_max d(theta_i, h_j), zero a and j,
/// where d(theta, psi) = (cos theta cos psi, cos theta sin psi, sin theta) and h_j =
/// end_yaw_ratio psi_j is the end heading (= psi_j, along the chord, at the default ratio 1).
/// Second step (i, j, b): from that end state to l_traj further along d(theta_i, h_j + psi_bar_b)
/// (same pitch, yaw turned by psi_bar_b about the end heading), ending at v_max
/// d(theta_i, h_j + end_yaw_ratio psi_bar_b); used for checks only, never flown.
/// First step (i, j) lasts T or longer (PeacockOptions, speed bound); second steps last T.
/// The fan is mirror symmetric in yaw (entry (i, Y-1-j) is (i, j) with y -> -y) and in pitch
/// ((P-1-i, j) is (i, j) with z -> -z): the constructor solves and samples the lower entry of
/// each pair and mirrors the rest exactly (12 of the 35 first steps at the defaults).
class PeacockBank {
 public:
  /// Builds the bank; throws real::Error from options.validate().
  explicit PeacockBank(const PeacockOptions& options = {});

  const PeacockOptions& options() const { return options_; }
  int pitchCount() const { return options_.pitch_samples; }
  int yawCount() const { return options_.yaw_samples; }
  int secondYawCount() const { return options_.second_yaw_samples; }
  double pitch(int i) const { return pitches_.at(i); }           ///< [rad] theta_i
  double yaw(int j) const { return yaws_.at(j); }                ///< [rad] psi_j
  double secondYaw(int b) const { return second_yaws_.at(b); }   ///< [rad] psi_bar_b
  double stepDuration() const { return options_.stepDuration(); }  ///< [s] T (before stretching)

  const PolynomialSegment<3>& firstStep_B(int i, int j) const { return first_B_.at(firstIndex(i, j)); }
  const PolynomialSegment<3>& secondStep_B(int i, int j, int b) const {
    return second_B_.at(secondIndex(i, j, b));
  }
  /// [m/s] bound on the speed of first step (i, j) over its whole duration (detail::speedBound).
  double firstStepPeakSpeed(int i, int j) const { return first_peak_speed_.at(firstIndex(i, j)); }
  /// Unit direction d(theta_i, psi_j) of first step (i, j) in B.
  Vec3 direction_B(int i, int j) const { return direction(pitch(i), yaw(j)); }

  /// Sample points per first / second step (both ends included) and their columns in B.
  int firstSampleCount() const { return first_intervals_ + 1; }
  int secondSampleCount() const { return second_intervals_ + 1; }
  Eigen::Matrix3Xd::ConstColsBlockXpr firstSamples_B(int i, int j) const {
    return first_samples_B_.middleCols(firstIndex(i, j) * firstSampleCount(), firstSampleCount());
  }
  /// Evaluated on access from the coefficients (not stored: see PlacedPeacockBank).
  Eigen::Matrix3Xd secondSamples_B(int i, int j, int b) const;
  /// [m] bound on the arc length between consecutive samples of any step (<= sample_spacing).
  double maxGap() const { return max_gap_; }
  /// [m] the same bound for the second steps alone (they are shared by every placement).
  double secondMaxGap() const { return second_gap_; }

  /// The bank at the pose (p_W, yaw): a rigid transform of coefficients and samples, no solve.
  /// This is the nominal case of eq. 4, the vehicle at v_max along its heading with zero
  /// acceleration and jerk; the yaw of a first step follows its velocity. The placement
  /// refers to this bank, which must outlive it.
  PlacedPeacockBank place(const Vec3& p_W, double yaw) const;

  /// The bank for an arbitrary start state (hover, after braking, after a global path): the
  /// fan is centred on start.yaw (HeadingMode::Lead: on the velocity heading of a start moving
  /// at least follow_heading_min_speed, and the yaw is leadYaw's profile) and each first step is re-solved in closed form from start's
  /// p, v, a, j to the same end states as place(start.p_W, start.yaw). The duration starts at
  /// T' = 2 l_traj / (min(|v|, v_max) + v_max), so the mean speed runs from the start speed to
  /// v_max instead of overshooting (T' = T at v_max, 2T from hover), and is then stretched per
  /// step for the speed bound (PeacockOptions.max_speed_ratio). The second steps start at
  /// the unchanged end states, so they are the rigidly placed ones. Yaw follows the velocity
  /// when the start already does (see PeacockOptions.follow_heading_*); otherwise it is the
  /// smooth profile from (start.yaw, start.yaw_rate) to the end heading (smoothYaw), whose peak
  /// rate with start.yaw_rate = 0 is 35/16 end_yaw_ratio |psi_j| / T' (T' >= its unstretched
  /// value): at most 0.39 rad/s at the defaults, within yaw_rate_max; validate() does not check
  /// it, and a wide fan at end_yaw_ratio 2 can exceed yaw_rate_max from a fast start.
  /// Throws real::Error naming the field when start is not finite.
  PlacedPeacockBank placeFrom(const FlatState& start) const;
  /// The same with the fan centred on `fan_yaw` [rad] instead, whatever the start's yaw and
  /// velocity (HeadingMode::Lead: the yaw still starts at start.yaw and turns towards each
  /// step's end as leadYaw allows). The Explorer's recovery uses it at rest to fly towards
  /// open space beside or behind the camera while turning, instead of turning in place first.
  /// Throws real::Error naming the field when start or fan_yaw is not finite.
  PlacedPeacockBank placeFrom(const FlatState& start, double fan_yaw) const;

  static Vec3 direction(double pitch, double yaw);

 private:
  friend class PlacedPeacockBank;
  /// placeFrom with the fan centred on frame_yaw; start is validated by the caller.
  PlacedPeacockBank placeAt(const FlatState& start, double frame_yaw) const;
  int firstIndex(int i, int j) const { return i * yawCount() + j; }
  int secondIndex(int i, int j, int b) const { return firstIndex(i, j) * secondYawCount() + b; }

  PeacockOptions options_;
  std::vector<double> pitches_, yaws_, second_yaws_;
  std::vector<PolynomialSegment<3>> first_B_, second_B_;
  std::vector<double> first_peak_speed_;  // [m/s] speed bound per first step
  int first_intervals_ = 0, second_intervals_ = 0;
  Eigen::Matrix3Xd first_samples_B_;
  Eigen::Matrix<double, 8, Eigen::Dynamic> second_basis_;  // powers of the second-step sample instants
  double max_gap_ = 0.0, second_gap_ = 0.0;
};

/// A Peacock bank placed in the world (PeacockBank::place / placeFrom). First steps and their
/// samples are stored in W; second-step samples are evaluated on access from the rigidly
/// transformed coefficients (most are never asked for once their first step is blocked).
class PlacedPeacockBank {
 public:
  const PeacockBank& bank() const { return *bank_; }
  int pitchCount() const { return bank_->pitchCount(); }
  int yawCount() const { return bank_->yawCount(); }
  int secondYawCount() const { return bank_->secondYawCount(); }
  const Vec3& origin_W() const { return p_W_; }
  double heading() const { return yaw_; }  ///< [rad] yaw of B in W
  const Eigen::Matrix3d& R_WB() const { return R_WB_; }
  /// [s] duration of first step (i, j): T or T', stretched for the speed bound.
  double firstStepDuration(int i, int j) const { return firstStep_W(i, j).duration(); }
  YawMode firstStepYawMode() const { return yaw_mode_; }
  /// [m/s] bound on the speed of first step (i, j) over its duration (detail::speedBound).
  double firstStepPeakSpeed(int i, int j) const { return first_peak_speed_.at(bank_->firstIndex(i, j)); }
  /// [m/s] the first steps' speed bound: PeacockOptions::speedLimitFrom(|v_start|), or
  /// max_speed_ratio v_max for place().
  double speedLimit() const { return speed_limit_; }
  /// Whether first step (i, j) keeps |v| <= speedLimit() (true for every entry from rest, at
  /// cruise, or from the end or middle of any bank step: tests/trajectory/test_peacock_speed.cpp).
  bool firstStepWithinSpeedBound(int i, int j) const { return firstStepPeakSpeed(i, j) <= speed_limit_; }

  /// World-frame segment of first step (i, j), local time from 0.
  const PolynomialSegment<3>& firstStep_W(int i, int j) const { return first_W_.at(bank_->firstIndex(i, j)); }
  /// First step (i, j) as a Trajectory starting at `start_time` [s], with its yaw plan.
  Trajectory firstStepTrajectory(int i, int j, double start_time) const;
  /// Its sample points in W (firstSampleCount() columns, both ends included, uniform in its
  /// own duration).
  int firstSampleCount() const { return first_intervals_ + 1; }
  Eigen::Matrix3Xd::ConstColsBlockXpr firstSamples_W(int i, int j) const {
    return first_samples_W_.middleCols(bank_->firstIndex(i, j) * firstSampleCount(), firstSampleCount());
  }
  Vec3 endPoint_W(int i, int j) const { return p_W_ + R_WB_ * bank_->firstSamples_B(i, j).rightCols<1>(); }
  /// [rad] world yaw of the end velocity of first step (i, j): heading() + end_yaw_ratio psi_j
  /// (heading() + psi_j at the default ratio 1).
  double endHeading(int i, int j) const {
    const PolynomialSegment<3>& seg = firstStep_W(i, j);
    const Vec3 v = seg.evaluate(seg.duration(), 1);
    return std::atan2(v.y(), v.x());
  }

  /// Sample points of second step (i, j, b) in W (secondSampleCount() columns).
  int secondSampleCount() const { return bank_->secondSampleCount(); }
  Eigen::Matrix3Xd secondSamples_W(int i, int j, int b) const;

  /// [m] bound on the arc length between consecutive samples of any first or second step.
  double maxGap() const { return max_gap_; }

 private:
  friend class PeacockBank;
  explicit PlacedPeacockBank(const PeacockBank& bank) : bank_(&bank) {}

  const PeacockBank* bank_;
  Vec3 p_W_ = Vec3::Zero();
  double yaw_ = 0.0;             // heading of B
  double start_yaw_ = 0.0;       // the start's yaw (Lead: B follows the velocity instead)
  double start_yaw_rate_ = 0.0;
  bool lead_ = false;            // HeadingMode::Lead
  Eigen::Matrix3d R_WB_ = Eigen::Matrix3d::Identity();
  YawMode yaw_mode_ = YawMode::FollowVelocity;
  std::vector<PolynomialSegment<3>> first_W_;
  std::vector<double> first_peak_speed_;  // [m/s] speed bound per first step
  double speed_limit_ = 0.0;              // [m/s] speedLimit()
  int first_intervals_ = 0;
  Eigen::Matrix3Xd first_samples_W_;
  double max_gap_ = 0.0;
};

}  // namespace real
