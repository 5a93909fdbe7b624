#include "real/trajectory/peacock_bank.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "real/trajectory/detail/derivative_bound.hpp"
#include "real/trajectory/detail/uniform_sampling.hpp"
#include "real/trajectory/min_snap_segment.hpp"

namespace real {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// `count` angles evenly over [-spread, spread], exactly antisymmetric (a[count - 1 - k] =
/// -a[k], the middle one 0): the bank solves one half of each fan and mirrors the other.
std::vector<double> spreadAngles(int count, double spread) {
  std::vector<double> a(static_cast<std::size_t>(count), 0.0);
  if (count == 1) return a;
  for (int k = 0; 2 * k < count - 1; ++k) {
    a[k] = -spread + 2.0 * spread * k / (count - 1);
    a[count - 1 - k] = -a[k];
  }
  return a;
}

/// The image of a segment under y -> flip_y y, z -> flip_z z (each +-1): a reflection through
/// the x-z and / or x-y plane of B. Exact: only signs change, so every norm, bound and sample
/// of the image is bit for bit that of the original.
PolynomialSegment<3> mirrored(const PolynomialSegment<3>& segment, double flip_y, double flip_z) {
  PolynomialSegment<3>::Coefficients c = segment.coefficients();
  c.col(1) *= flip_y;
  c.col(2) *= flip_z;
  return PolynomialSegment<3>(c, segment.duration());
}

/// The lower index of the mirror pair (k, count - 1 - k) of an antisymmetric grid.
int lowerOfPair(int k, int count) { return std::min(k, count - 1 - k); }

Eigen::Matrix3d yawRotation(double yaw) {
  Eigen::Matrix3d R;
  const double c = std::cos(yaw), s = std::sin(yaw);
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

/// Boundary (p, v, a = 0, j = 0).
BoundaryState<3> movingBoundary(const Vec3& p, const Vec3& v) {
  BoundaryState<3> b = BoundaryState<3>::Zero();
  b.row(0) = p.transpose();
  b.row(1) = v.transpose();
  return b;
}

/// Peak |d/dt atan2(v_y, v_x)| of a segment on 400 uniform instants.
double peakHeadingRate(const PolynomialSegment<3>& seg) {
  double peak = 0.0;
  for (int k = 0; k <= 400; ++k) {
    const double t = seg.duration() * k / 400.0;
    const Vec3 v = seg.evaluate(t, 1), a = seg.evaluate(t, 2);
    const double s2 = v.x() * v.x() + v.y() * v.y();
    if (s2 > 1e-12) peak = std::max(peak, std::abs(v.x() * a.y() - v.y() * a.x()) / s2);
  }
  return peak;
}

/// Root finding on the stretch stops once the bracket is this narrow [fraction of T0] or the
/// step found is within kSpeedTolerance [fraction of v_max] of the bound: a near-shortest
/// duration (0.1 % of T0 is a millimetre-per-second of mean speed at the defaults).
constexpr double kStretchTolerance = 1e-3;
constexpr double kSpeedTolerance = 2e-3;
constexpr int kMaxStretchRounds = 16;

struct BoundedStep {
  PolynomialSegment<3> segment;
  double peak_speed = 0.0;  ///< [m/s] detail::speedBound of segment
};

/// The minimum-snap step from `start` to `end` over a near-shortest duration in
/// [T0, max_duration_stretch T0] whose speed bound is <= `limit` [m/s]; when no tried duration
/// does, the slowest tried (never faster than over T0). Regula falsi with the Illinois modification on
/// peak(T) - limit (smooth where the mid-step peak decides, flat at v_max beyond: the halving
/// keeps it converging there). A returned step always satisfies its bound when any bracket
/// end does, whether or not the peak falls monotonically with the duration.
BoundedStep speedBoundedStep(const BoundaryState<3>& start, const BoundaryState<3>& end, double T0,
                             double limit, const PeacockOptions& o) {
  const auto solve = [&](double T) {
    const PolynomialSegment<3> seg = MinSnapBoundaryInverse(T).solve<3>(start, end);
    return BoundedStep{seg, detail::speedBound(seg, detail::kSpeedBoundIntervals)};
  };
  BoundedStep low = solve(T0);
  if (low.peak_speed <= limit || o.max_duration_stretch <= 1.0) return low;
  // First guess: stretch by 3/4 of the relative overshoot, just above what every measured
  // step needed (the default corners need 1/2 of it, the sharpest re-solved ones 0.72).
  double a = T0, fa = low.peak_speed - limit;
  double b = std::min(1.0 + 0.75 * (low.peak_speed / limit - 1.0), o.max_duration_stretch) * T0;
  BoundedStep fits = solve(b);
  double fb = fits.peak_speed - limit;
  if (fb > 0.0 && b < o.max_duration_stretch * T0) {  // not enough: bracket up to the longest
    BoundedStep longest = solve(o.max_duration_stretch * T0);
    if (longest.peak_speed - limit > 0.0) {
      // Unbounded (a start accelerating hard: a longer step may even be faster): the slowest
      // of the three tried, never faster than the unstretched step.
      for (BoundedStep* c : {&fits, &longest}) {
        if (c->peak_speed < low.peak_speed) low = std::move(*c);
      }
      return low;
    }
    a = b;
    fa = fb;
    b = o.max_duration_stretch * T0;
    fits = std::move(longest);
    fb = fits.peak_speed - limit;
  }
  if (fb > 0.0) return fits.peak_speed < low.peak_speed ? fits : low;
  int kept = 0;  // which end stayed last round: +1 a, -1 b
  for (int round = 0; round < kMaxStretchRounds; ++round) {
    if (b - a <= kStretchTolerance * T0 || fits.peak_speed >= limit - kSpeedTolerance * o.v_max) break;
    const double c = std::clamp((a * fb - b * fa) / (fb - fa), a + 0.01 * (b - a), b - 0.01 * (b - a));
    BoundedStep trial = solve(c);
    const double fc = trial.peak_speed - limit;
    if (fc <= 0.0) {
      b = c;
      fb = fc;
      fits = std::move(trial);
      if (kept == +1) fa *= 0.5;
      kept = +1;
    } else {
      a = c;
      fa = fc;
      if (kept == -1) fb *= 0.5;
      kept = -1;
    }
  }
  return fits;
}

void requireCount(int value, const char* field) {
  if (value < 1) {
    throw Error(std::string("PeacockOptions.") + field + " must be >= 1, got " + std::to_string(value));
  }
}

void requireAtMost(double value, double limit, const char* field, const std::string& why) {
  if (!(value <= limit)) {
    throw Error(std::string("PeacockOptions.") + field + " must be <= " + detail::toString(limit) +
                " (" + why + "), got " + detail::toString(value));
  }
}

}  // namespace

void PeacockOptions::validate() const {
  detail::requirePositive(v_max, "PeacockOptions.v_max");
  detail::requirePositive(trajectory_length, "PeacockOptions.trajectory_length");
  requireCount(pitch_samples, "pitch_samples");
  requireCount(yaw_samples, "yaw_samples");
  requireCount(second_yaw_samples, "second_yaw_samples");
  detail::requirePositive(fov_horizontal, "PeacockOptions.fov_horizontal");
  detail::requirePositive(fov_vertical, "PeacockOptions.fov_vertical");
  requireAtMost(fov_horizontal, kPi, "fov_horizontal", "a pinhole camera");
  requireAtMost(fov_vertical, kPi, "fov_vertical", "a pinhole camera");
  detail::requireNonNegative(pitch_spread, "PeacockOptions.pitch_spread");
  detail::requireNonNegative(yaw_spread, "PeacockOptions.yaw_spread");
  detail::requireNonNegative(second_yaw_spread, "PeacockOptions.second_yaw_spread");
  requireAtMost(pitch_spread, 0.5 * fov_vertical, "pitch_spread", "half of fov_vertical");
  requireAtMost(yaw_spread, 0.5 * fov_horizontal, "yaw_spread", "half of fov_horizontal");
  requireAtMost(second_yaw_spread, 0.5 * kPi, "second_yaw_spread", "a quarter turn");
  detail::requirePositive(sample_spacing, "PeacockOptions.sample_spacing");
  requireAtMost(sample_spacing, 0.3, "sample_spacing", "the 0.3 m voxel edge of Table I");
  detail::requirePositive(yaw_rate_max, "PeacockOptions.yaw_rate_max");
  if (!(max_speed_ratio > 1.0) || !std::isfinite(max_speed_ratio)) {
    throw Error("PeacockOptions.max_speed_ratio must be > 1 and finite (the ends fly at v_max), got " +
                detail::toString(max_speed_ratio));
  }
  if (!(max_duration_stretch >= 1.0) || !std::isfinite(max_duration_stretch)) {
    throw Error("PeacockOptions.max_duration_stretch must be >= 1 and finite, got " +
                detail::toString(max_duration_stretch));
  }
  if (!(end_yaw_ratio >= 1.0 && end_yaw_ratio <= 2.0)) {
    throw Error("PeacockOptions.end_yaw_ratio must be in [1, 2] (1: end heading = chord, 2: a circular arc), got " +
                detail::toString(end_yaw_ratio));
  }
  detail::requireNonNegative(follow_heading_min_speed, "PeacockOptions.follow_heading_min_speed");
  detail::requireNonNegative(follow_heading_tolerance, "PeacockOptions.follow_heading_tolerance");
  detail::requirePositive(yaw_acceleration_max, "PeacockOptions.yaw_acceleration_max");
  if (heading == HeadingMode::Lead) return;  // the yaw profile keeps the limits itself (leadYaw)
  const double rate = outermostYawRate();
  if (rate > yaw_rate_max) {
    throw Error("PeacockOptions.yaw_spread " + detail::toString(yaw_spread) +
                " rad makes the outermost first step turn its heading at " + detail::toString(rate) +
                " rad/s, above yaw_rate_max " + detail::toString(yaw_rate_max) +
                " rad/s (narrow the fan, lower v_max or lengthen trajectory_length)");
  }
}

double PeacockOptions::outermostYawRate() const {
  const double theta = pitch_samples > 1 ? pitch_spread : 0.0;
  const double psi = yaw_samples > 1 ? yaw_spread : 0.0;
  const Vec3 d = PeacockBank::direction(theta, psi);
  const Vec3 e = PeacockBank::direction(theta, end_yaw_ratio * psi);
  const auto outer = minSnapSegment<3>(movingBoundary(Vec3::Zero(), v_max * Vec3::UnitX()),
                                       movingBoundary(trajectory_length * d, v_max * e), stepDuration());
  return peakHeadingRate(outer);
}

Vec3 PeacockBank::direction(double pitch, double yaw) {
  return Vec3(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
}

PeacockBank::PeacockBank(const PeacockOptions& options) : options_(options) {
  options_.validate();
  const PeacockOptions& o = options_;
  pitches_ = spreadAngles(o.pitch_samples, o.pitch_spread);
  yaws_ = spreadAngles(o.yaw_samples, o.yaw_spread);
  second_yaws_ = spreadAngles(o.second_yaw_samples, o.second_yaw_spread);
  const MinSnapBoundaryInverse inverse(o.stepDuration());
  const double l = o.trajectory_length;
  const BoundaryState<3> start = movingBoundary(Vec3::Zero(), o.v_max * Vec3::UnitX());
  const int P = o.pitch_samples, Y = o.yaw_samples, B = o.second_yaw_samples;
  first_B_.resize(pitches_.size() * yaws_.size());
  first_peak_speed_.resize(first_B_.size());
  second_B_.resize(first_B_.size() * second_yaws_.size());
  // Mirror symmetry. The start (v_max along +x, a = j = 0) is unchanged by y -> -y and by
  // z -> -z, and the angle grids are exactly antisymmetric (spreadAngles), so first step
  // (P-1-i, j) is the image of (i, j) under z -> -z, (i, Y-1-j) its image under y -> -y, and
  // second step (i, Y-1-j, B-1-b) the y-image of (i, j, b). Only the lower entry of every pair
  // is solved and sampled (i <= P-1-i, j <= Y-1-j, and in the centre yaw column b <= B-1-b:
  // 12 of 35 first and 54 of 175 second steps at the defaults); each other entry is the exact
  // image of one built before it in index order. This is the bank eq. 4 defines, the same as
  // solving every entry up to rounding in the last digit. (Nothing in eq. 4 breaks the
  // symmetry: the steps are kinematic, without gravity; placeFrom's start state does, and it
  // re-solves every entry.)
  std::vector<PolynomialSegment<3>> solved_first, solved_second;  // in index order
  std::vector<int> solved_first_at;                               // their firstIndex
  for (int i = 0; i < P; ++i) {
    const double theta = pitches_[i];
    const int ci = lowerOfPair(i, P);
    const double flip_z = i == ci ? 1.0 : -1.0;
    for (int j = 0; j < Y; ++j) {
      const int cj = lowerOfPair(j, Y);
      const int at = firstIndex(i, j);
      if (ci != i || cj != j) {  // an image of (ci, cj) and of its second steps
        const double flip_y = j == cj ? 1.0 : -1.0;
        first_B_[at] = mirrored(first_B_[firstIndex(ci, cj)], flip_y, flip_z);
        first_peak_speed_[at] = first_peak_speed_[firstIndex(ci, cj)];
        for (int b = 0; b < B; ++b) {
          const int cb = j == cj ? b : B - 1 - b;
          second_B_[secondIndex(i, j, b)] = mirrored(second_B_[secondIndex(ci, cj, cb)], flip_y, flip_z);
        }
        continue;
      }
      const double psi = yaws_[j];
      const Vec3 d = direction(theta, psi);
      const double heading = o.end_yaw_ratio * psi;  // end velocity yaw in B
      const BoundaryState<3> end = movingBoundary(l * d, o.v_max * direction(theta, heading));
      BoundedStep step = speedBoundedStep(start, end, o.stepDuration(), o.max_speed_ratio * o.v_max, o);
      first_peak_speed_[at] = step.peak_speed;
      first_B_[at] = std::move(step.segment);
      solved_first.push_back(first_B_[at]);
      solved_first_at.push_back(at);
      const bool centre = j == Y - 1 - j;  // its second steps pair up among themselves
      for (int b = 0; b < B; ++b) {  // eq. 4, second line: turned by psi_bar_b about z
        if (centre && b > B - 1 - b) {
          second_B_[secondIndex(i, j, b)] = mirrored(second_B_[secondIndex(i, j, B - 1 - b)], -1.0, 1.0);
          continue;
        }
        const double psi_bar = second_yaws_[b];
        const Vec3 d2 = direction(theta, heading + psi_bar);
        const Vec3 e2 = direction(theta, heading + o.end_yaw_ratio * psi_bar);
        second_B_[secondIndex(i, j, b)] = inverse.solve<3>(end, movingBoundary(l * d + l * d2, o.v_max * e2));
        solved_second.push_back(second_B_[secondIndex(i, j, b)]);
      }
    }
  }
  // Sampled on the solved entries only: an image's samples are the mirrored samples, and its
  // arc-length bound is bit for bit the original's, so the common interval count is the same.
  Eigen::Matrix3Xd solved_samples;
  const double first_gap = detail::sampleUniform(solved_first, o.sample_spacing, &solved_samples, first_intervals_);
  const Eigen::Index cols = firstSampleCount();
  first_samples_B_.resize(3, static_cast<Eigen::Index>(first_B_.size()) * cols);
  for (std::size_t k = 0; k < solved_first_at.size(); ++k) {
    first_samples_B_.middleCols(static_cast<Eigen::Index>(solved_first_at[k]) * cols, cols) =
        solved_samples.middleCols(static_cast<Eigen::Index>(k) * cols, cols);
  }
  for (int i = 0; i < P; ++i) {
    for (int j = 0; j < Y; ++j) {
      const int ci = lowerOfPair(i, P), cj = lowerOfPair(j, Y);
      if (ci == i && cj == j) continue;
      auto image = first_samples_B_.middleCols(static_cast<Eigen::Index>(firstIndex(i, j)) * cols, cols);
      image = first_samples_B_.middleCols(static_cast<Eigen::Index>(firstIndex(ci, cj)) * cols, cols);
      if (cj != j) image.row(1) = -image.row(1);
      if (ci != i) image.row(2) = -image.row(2);
    }
  }
  // Second-step samples are not stored: most are never asked for (their first step is blocked),
  // and evaluating them on access costs about what transforming stored points would.
  second_gap_ = detail::sampleUniform(solved_second, o.sample_spacing, nullptr, second_intervals_, &second_basis_);
  max_gap_ = std::max(first_gap, second_gap_);
  if (!(max_gap_ <= o.sample_spacing)) {
    throw Error("PeacockOptions.sample_spacing " + detail::toString(o.sample_spacing) +
                " m would need more than " + std::to_string(detail::kMaxSampleIntervals) +
                " samples per step of trajectory_length " + detail::toString(l) + " m");
  }
}

PlacedPeacockBank PeacockBank::place(const Vec3& p_W, double yaw) const {
  detail::requireFinite(p_W, "PeacockBank::place p_W");
  detail::requireFinite(yaw, "PeacockBank::place yaw");
  PlacedPeacockBank placed(*this);
  placed.p_W_ = p_W;
  placed.yaw_ = wrapAngle(yaw);
  placed.start_yaw_ = placed.yaw_;
  placed.R_WB_ = yawRotation(yaw);
  placed.yaw_mode_ = YawMode::FollowVelocity;
  placed.first_W_.reserve(first_B_.size());
  for (const auto& seg : first_B_) placed.first_W_.push_back(seg.transformed(placed.R_WB_, p_W));
  placed.first_peak_speed_ = first_peak_speed_;  // speeds do not change under a rigid motion
  placed.speed_limit_ = options_.max_speed_ratio * options_.v_max;
  placed.first_intervals_ = first_intervals_;
  placed.first_samples_W_ = (placed.R_WB_ * first_samples_B_).colwise() + p_W;
  placed.max_gap_ = max_gap_;
  return placed;
}

PlacedPeacockBank PeacockBank::placeFrom(const FlatState& start) const {
  start.validate("PeacockBank::placeFrom start");
  const double horizontal = std::hypot(start.v_W.x(), start.v_W.y());
  const double velocity_heading = std::atan2(start.v_W.y(), start.v_W.x());
  // Lead: a moving start's fan is centred on where it flies, whatever the camera's yaw.
  const bool lead = options_.heading == HeadingMode::Lead;
  return placeAt(start, lead && horizontal >= options_.follow_heading_min_speed ? velocity_heading : start.yaw);
}

PlacedPeacockBank PeacockBank::placeFrom(const FlatState& start, double fan_yaw) const {
  start.validate("PeacockBank::placeFrom start");
  detail::requireFinite(fan_yaw, "PeacockBank::placeFrom fan_yaw");
  return placeAt(start, fan_yaw);
}

PlacedPeacockBank PeacockBank::placeAt(const FlatState& start, double frame_yaw) const {
  const PeacockOptions& o = options_;
  PlacedPeacockBank placed(*this);
  const double horizontal = std::hypot(start.v_W.x(), start.v_W.y());
  const double velocity_heading = std::atan2(start.v_W.y(), start.v_W.x());
  placed.lead_ = o.heading == HeadingMode::Lead;
  placed.p_W_ = start.p_W;
  placed.yaw_ = wrapAngle(frame_yaw);
  placed.start_yaw_ = wrapAngle(start.yaw);
  placed.start_yaw_rate_ = start.yaw_rate;
  placed.R_WB_ = yawRotation(frame_yaw);
  const double speed = std::min(start.v_W.norm(), o.v_max);
  const double T0 = 2.0 * o.trajectory_length / (speed + o.v_max);
  placed.speed_limit_ = o.speedLimitFrom(start.v_W.norm());
  BoundaryState<3> b0;
  b0 << start.p_W.transpose(), start.v_W.transpose(), start.a_W.transpose(), start.j_W.transpose();
  placed.first_W_.reserve(first_B_.size());
  placed.first_peak_speed_.reserve(first_B_.size());
  for (double theta : pitches_) {
    for (double psi : yaws_) {
      const Vec3 d_W = placed.R_WB_ * direction(theta, psi);
      const Vec3 e_W = placed.R_WB_ * direction(theta, o.end_yaw_ratio * psi);
      BoundedStep step =
          speedBoundedStep(b0, movingBoundary(start.p_W + o.trajectory_length * d_W, o.v_max * e_W), T0,
                           placed.speed_limit_, o);
      placed.first_W_.push_back(std::move(step.segment));
      placed.first_peak_speed_.push_back(step.peak_speed);
    }
  }
  const double gap = detail::sampleUniform(placed.first_W_, o.sample_spacing,
                                           &placed.first_samples_W_, placed.first_intervals_);
  placed.max_gap_ = std::max(gap, second_gap_);
  const bool follows = !placed.lead_ && horizontal >= o.follow_heading_min_speed &&
                       std::abs(wrapAngle(velocity_heading - start.yaw)) <= o.follow_heading_tolerance;
  placed.yaw_mode_ = follows ? YawMode::FollowVelocity : YawMode::Profile;
  return placed;
}

Eigen::Matrix3Xd PeacockBank::secondSamples_B(int i, int j, int b) const {
  return detail::samplesAt(secondStep_B(i, j, b), second_basis_);
}

Eigen::Matrix3Xd PlacedPeacockBank::secondSamples_W(int i, int j, int b) const {
  return detail::samplesAt(bank_->secondStep_B(i, j, b).transformed(R_WB_, p_W_), bank_->second_basis_);
}

Trajectory PlacedPeacockBank::firstStepTrajectory(int i, int j, double start_time) const {
  const PolynomialSegment<3>& seg = firstStep_W(i, j);
  if (yaw_mode_ == YawMode::FollowVelocity) {
    return Trajectory(seg, YawPlan::followVelocity(yaw_), start_time);
  }
  if (lead_) {
    const PeacockOptions& o = bank_->options();
    return Trajectory(seg, YawPlan::fromProfile(leadYaw(start_yaw_, start_yaw_rate_, endHeading(i, j), seg.duration(),
                                                        o.yaw_rate_max, o.yaw_acceleration_max)),
                      start_time);
  }
  return Trajectory(seg, YawPlan::fromProfile(smoothYaw(start_yaw_, endHeading(i, j), seg.duration(),
                                                        start_yaw_rate_)),
                    start_time);
}

}  // namespace real
