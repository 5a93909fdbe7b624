// The local planner on the placed Peacock bank: the adapter from PlacedPeacockBank to what
// scoring needs (sample reach, yaw change, peak yaw rate), read lazily.

#include <algorithm>
#include <cmath>

#include "real/planning/local_planner.hpp"
#include "real/trajectory/detail/derivative_bound.hpp"
#include "score_matrix.hpp"

namespace real {

namespace {

/// [m] How far a point of a segment sampled at n uniform intervals can be from its nearest
/// sample. Between instants t_m and t_m+1 = t_m + dt, the curve x(t) stays within
/// (t - t_m)(t_m+1 - t) / 2 * sup|x''| <= dt^2 / 8 * A of the chord (the linear-interpolation
/// error bound, which holds for vector functions: the error is the integral of x'' against a
/// non-negative kernel of total weight (t - t_m)(t_m+1 - t) / 2), and every chord point is
/// within chord / 2 of an end. So reach <= chord / 2 + A dt^2 / 8.
double polynomialReach(double max_chord, double acceleration_bound, double dt) {
  return 0.5 * max_chord + acceleration_bound * dt * dt / 8.0;
}

/// The score matrix's view of a placed bank: first steps read in place, second steps evaluated
/// only when asked for (most are not, once their first step is blocked).
class BankSource {
 public:
  explicit BankSource(const PlacedPeacockBank& placed) : placed_(placed) {
    const PeacockBank& bank = placed.bank();
    const int rows = rows_(), cols = cols_();
    double a_first = 0.0, a_second = 0.0, T_first = 0.0;
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        a_first = std::max(a_first, detail::derivativeBound(placed.firstStep_W(i, j), 2));
        T_first = std::max(T_first, placed.firstStepDuration(i, j));  // steps differ (speed bound)
        // Rigid placement keeps |x''|, so the body-frame second steps give the same bound.
        for (int b = 0; b < seconds(); ++b) {
          a_second = std::max(a_second, detail::derivativeBound(bank.secondStep_B(i, j, b), 2));
        }
      }
    }
    const double dt_first = T_first / (placed.firstSampleCount() - 1);
    const double dt_second =
        bank.secondStep_B(0, 0, 0).duration() / (placed.secondSampleCount() - 1);
    reach_ = std::max(polynomialReach(placed.maxGap(), a_first, dt_first),
                      polynomialReach(placed.maxGap(), a_second, dt_second));
    computeYaw();
  }

  int rows() const { return rows_(); }
  int cols() const { return cols_(); }
  int seconds() const { return placed_.secondYawCount(); }
  double reach() const { return reach_; }
  /// The first steps' samples grown by 1.2 l_traj, which holds the second steps, and kept
  /// within 4 l_traj of the start, which holds every step from a state the vehicle can fly (a
  /// step that strays further, e.g. from a very fast start, is still answered exactly, by the
  /// map: see SphereChecker). The second bound keeps the checker's memory set by the options,
  /// not by the start state.
  Aabb region() const {
    Aabb box{placed_.origin_W(), placed_.origin_W()};
    for (int i = 0; i < rows_(); ++i) {
      for (int j = 0; j < cols_(); ++j) {
        const auto samples = placed_.firstSamples_W(i, j);
        box.min = box.min.cwiseMin(samples.rowwise().minCoeff());
        box.max = box.max.cwiseMax(samples.rowwise().maxCoeff());
      }
    }
    const double l = placed_.bank().options().trajectory_length;
    const Vec3 reach = Vec3::Constant(4.0 * l);
    return Aabb{(box.min.array() - 1.2 * l).max((placed_.origin_W() - reach).array()),
                (box.max.array() + 1.2 * l).min((placed_.origin_W() + reach).array())};
  }
  detail::PointBlock first(std::size_t e) const {
    const auto block = placed_.firstSamples_W(row(e), col(e));
    return detail::PointBlock(block.data(), 3, block.cols());
  }
  double yawChange(std::size_t e) const { return yaw_change_[e]; }
  double peakYawRate(std::size_t e) const { return peak_yaw_rate_[e]; }
  detail::PointBlock second(std::size_t e, int b) {
    buffer_ = placed_.secondSamples_W(row(e), col(e), b);
    return detail::PointBlock(buffer_.data(), 3, buffer_.cols());
  }

 private:
  int rows_() const { return placed_.pitchCount(); }
  int cols_() const { return placed_.yawCount(); }
  int row(std::size_t e) const { return static_cast<int>(e) / cols_(); }
  int col(std::size_t e) const { return static_cast<int>(e) % cols_(); }

  /// Δψ = end heading - current heading, and the peak |ψ̇| over 2n + 1 instants (the sample
  /// instants and the midpoints between them) of the yaw the first step will fly: the velocity
  /// heading (ψ̇ = (v_x a_y - v_y a_x) / |v_xy|^2, 0 below Trajectory::kHeadingSpeed), or the
  /// smooth yaw profile of placeFrom when the start does not follow its velocity.
  void computeYaw() {
    const int n = 2 * (placed_.firstSampleCount() - 1);
    for (int i = 0; i < rows_(); ++i) {
      for (int j = 0; j < cols_(); ++j) {
        const double T = placed_.firstStepDuration(i, j);
        yaw_change_.push_back(wrapAngle(placed_.endHeading(i, j) - placed_.heading()));
        double peak = 0.0;
        if (placed_.firstStepYawMode() == YawMode::FollowVelocity) {
          const auto& c = placed_.firstStep_W(i, j).coefficients();
          for (int m = 0; m <= n; ++m) {
            const double t = T * m / n;
            // Horner for x' and x'' (PolynomialSegment::evaluate formats an error message on
            // every call, which dominated this loop).
            Vec3 v = Vec3::Zero(), a = Vec3::Zero();
            for (int k = PolynomialSegment<3>::kOrder; k >= 1; --k) {
              v = v * t + k * c.row(k).transpose();
              if (k >= 2) a = a * t + k * (k - 1) * c.row(k).transpose();
            }
            const double v2 = v.head<2>().squaredNorm();
            if (v2 < Trajectory::kHeadingSpeed * Trajectory::kHeadingSpeed) continue;
            peak = std::max(peak, std::abs(v.x() * a.y() - v.y() * a.x()) / v2);
          }
        } else {
          const Trajectory traj = placed_.firstStepTrajectory(i, j, 0.0);
          const PolynomialSegment<1>& profile = traj.piece(0).yaw.profile;
          for (int m = 0; m <= n; ++m) {
            peak = std::max(peak, std::abs(profile.evaluate(T * m / n, 1)(0)));
          }
        }
        peak_yaw_rate_.push_back(peak);
      }
    }
  }

  const PlacedPeacockBank& placed_;
  double reach_ = 0.0;
  std::vector<double> yaw_change_, peak_yaw_rate_;
  Eigen::Matrix3Xd buffer_;
};

std::vector<Vec3> columns(const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  std::vector<Vec3> out(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index k = 0; k < points.cols(); ++k) out[static_cast<std::size_t>(k)] = points.col(k);
  return out;
}

}  // namespace

PeacockSamples samplesFromBank(const PlacedPeacockBank& placed) {
  BankSource source(placed);
  PeacockSamples out;
  out.pitch_count = source.rows();
  out.yaw_count = source.cols();
  out.second_count = source.seconds();
  out.sample_reach = source.reach();
  for (std::size_t e = 0; e < static_cast<std::size_t>(out.entryCount()); ++e) {
    out.first.push_back(
        FirstStepSamples{columns(source.first(e)), source.yawChange(e), source.peakYawRate(e)});
    for (int b = 0; b < out.second_count; ++b) out.second_points_W.push_back(columns(source.second(e, b)));
  }
  return out;
}

LocalPlanResult LocalPlanner::plan(const MapView& map, const PlacedPeacockBank& bank,
                                   const std::vector<Vec3>& f_new_W,
                                   const FrontierInViewQuery& f_map_in_view) const {
  detail::validatePlanInputs(f_new_W, f_map_in_view);
  BankSource source(bank);
  return detail::scoreBank(options_, map, source, f_new_W, f_map_in_view);
}

}  // namespace real
