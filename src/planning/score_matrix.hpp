#pragma once
// Private to the local planner: the score matrix G_L = Λ ⊙ Γ (eq. 5) over any source of bank
// samples (PeacockSamples, or a placed Peacock bank read lazily).

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "real/planning/local_planner.hpp"
#include "sphere_checker.hpp"

namespace real::detail {

/// The samples of one trajectory, one column per point (no copy of the caller's storage).
using PointBlock = Eigen::Map<const Eigen::Matrix3Xd>;

inline void validatePlanInputs(const std::vector<Vec3>& f_new_W,
                               const FrontierInViewQuery& f_map_in_view) {
  for (std::size_t k = 0; k < f_new_W.size(); ++k) {
    if (!f_new_W[k].allFinite()) {
      requireFinite(f_new_W[k], "LocalPlanner::plan F_new cell " + std::to_string(k));
    }
  }
  require(static_cast<bool>(f_map_in_view),
          "LocalPlanner::plan needs an f_map_in_view callback, got an empty one");
}

/// [m] Margin of the look-ahead ball (see samplesFree); 0.3 m measured fastest of 0.15, 0.3 and
/// 0.45 in BM_LocalPlannerScore.
constexpr double kLookAhead = 0.3;

/// Are the balls of radius R at samples [from, end) of one trajectory all free? Stops at the
/// first blocked one. Same answer as testing each ball, with fewer tests: when the ball of
/// radius R + kLookAhead at s_k is free, so is the R-ball of every s_j with |s_j - s_k| <=
/// kLookAhead (a voxel within R of s_j is within R + kLookAhead of s_k), and those are skipped.
/// After a look-ahead ball fails, the following samples are tested one by one until the
/// trajectory has moved kLookAhead away (an obstacle that near would fail it again). Free
/// look-ahead balls are remembered, and a sample inside one found by another trajectory (the
/// fan's steps run close together near their shared start and ends) is not tested again.
inline bool samplesFree(SphereChecker& spheres, const PointBlock& points, Eigen::Index from,
                        double R) {
  const Eigen::Index n = points.cols();
  // The far end first: a step that is blocked is most often blocked there (a wall ahead, the
  // unknown beyond the sensor range), and one test then decides it. Same answer either way.
  if (n - from >= 2 && !spheres.covered(points.col(n - 1), R) &&
      !spheres.isFree(points.col(n - 1), R)) {
    return false;
  }
  const double near2 = kLookAhead * kLookAhead;
  Eigen::Index k = from;
  while (k < n) {
    const Vec3 c = points.col(k);
    if (spheres.covered(c, R)) {  // inside a look-ahead ball of an earlier trajectory
      ++k;
      continue;
    }
    if (spheres.isFree(c, R + kLookAhead)) {
      spheres.rememberFreeBall(c, R + kLookAhead);
      for (++k; k < n && (points.col(k) - c).squaredNorm() <= near2;) ++k;
      continue;
    }
    for (; k < n && (points.col(k) - c).squaredNorm() <= near2; ++k) {
      if (!spheres.isFree(points.col(k), R)) return false;
    }
  }
  return true;
}

/// Λ, Γ, G_L, the argmax and the status (see LocalPlanner::plan). `Source` provides rows(),
/// cols(), seconds(), reach(), region(), first(e), yawChange(e), peakYawRate(e), second(e, b).
template <typename Source>
LocalPlanResult scoreBank(const LocalPlannerOptions& options, const MapView& map, Source& bank,
                          const std::vector<Vec3>& f_new_W,
                          const FrontierInViewQuery& f_map_in_view) {
  const int rows = bank.rows(), cols = bank.cols(), B = bank.seconds();
  const double radius = options.vehicle_radius + bank.reach() + 1e-9;

  LocalPlanResult result;
  result.Lambda = Eigen::MatrixXd::Zero(rows, cols);
  result.Gamma = Eigen::MatrixXd::Ones(rows, cols);
  result.clear_second_steps = Eigen::MatrixXi::Zero(rows, cols);
  result.frontier_cells = Eigen::MatrixXi::Zero(rows, cols);
  result.states.assign(static_cast<std::size_t>(rows * cols), EntryState::FirstStepBlocked);

  // Λ: collision matrix. The start sample is shared by every first step (the current position):
  // it is checked once and skipped wherever it recurs exactly.
  const Vec3 start_W = bank.first(0).col(0);
  SphereChecker spheres(map, radius + kLookAhead, bank.region(), options.use_map_sphere_queries);
  const bool start_free = spheres.isFree(start_W, radius);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const std::size_t e = static_cast<std::size_t>(i * cols + j);
      // A relative 1e-6 over the limit is rounding: a start taken from a hover turn at
      // yaw_rate_max reads 1 + 1e-14 of it, and a leading yaw continuing that turn peaks a
      // few 1e-8 above its start between leadYaw's instants.
      if (bank.peakYawRate(e) > options.yaw_rate_max * (1.0 + 1e-6)) {
        result.states[e] = EntryState::YawRateExceeded;
        continue;
      }
      const PointBlock first = bank.first(e);
      const bool shares_start = first.col(0) == start_W;
      if (shares_start && !start_free) continue;  // FirstStepBlocked
      if (!samplesFree(spheres, first, shares_start ? 1 : 0, radius)) {
        continue;  // FirstStepBlocked; its second steps cannot count
      }
      const Vec3 end_W = first.col(first.cols() - 1);
      int clear = 0;
      for (int b = 0; b < B; ++b) {
        const PointBlock second = bank.second(e, b);
        const Eigen::Index from = second.col(0) == end_W ? 1 : 0;
        if (samplesFree(spheres, second, from, radius)) ++clear;
      }
      result.clear_second_steps(i, j) = clear;
      result.Lambda(i, j) = options.lambda * clear;
      result.states[e] = clear > 0 ? EntryState::Clear : EntryState::NoClearSecondStep;
    }
  }

  result.sphere_checks = spheres.checks();

  // Γ: every F_new cell votes for the first step whose end point is nearest (brute force over
  // the few dozen ends; ties go to the lowest linear index).
  std::vector<Vec3> ends_W;
  for (int e = 0; e < rows * cols; ++e) {
    const PointBlock first = bank.first(static_cast<std::size_t>(e));
    ends_W.push_back(first.col(first.cols() - 1));
  }
  for (const Vec3& p_f : f_new_W) {
    double best = std::numeric_limits<double>::infinity();
    int best_e = 0;
    for (int e = 0; e < rows * cols; ++e) {
      const double d2 = (ends_W[static_cast<std::size_t>(e)] - p_f).squaredNorm();
      if (d2 < best) {
        best = d2;
        best_e = e;
      }
    }
    ++result.frontier_cells(best_e / cols, best_e % cols);
  }
  result.Gamma.array() += options.gamma * result.frontier_cells.cast<double>().array();

  // G_L = Λ ⊙ Γ, eq. (5), and its argmax with smooth deterministic ties.
  result.G_L = result.Lambda.cwiseProduct(result.Gamma);
  double best_score = 0.0, best_yaw = 0.0, best_climb = 0.0;
  for (int e = 0; e < rows * cols; ++e) {
    const int i = e / cols, j = e % cols;
    const double score = result.G_L(i, j);
    if (!(score > 0.0)) continue;
    const double yaw = std::abs(bank.yawChange(static_cast<std::size_t>(e)));
    const double climb = std::abs(ends_W[static_cast<std::size_t>(e)].z() - start_W.z());
    const bool better =
        !result.chosen || score > best_score ||
        (score == best_score && (yaw < best_yaw || (yaw == best_yaw && climb < best_climb)));
    if (better) {
      result.chosen = EntryIndex{i, j};
      best_score = score;
      best_yaw = yaw;
      best_climb = climb;
    }
  }

  if (f_new_W.empty()) {
    if (!result.chosen) {
      result.status = LocalPlanStatus::CollisionAhead;
    } else if (!f_map_in_view()) {
      result.status = LocalPlanStatus::DeadEnd;
    } else {
      result.status = LocalPlanStatus::Found;
    }
  } else {
    result.status = result.chosen ? LocalPlanStatus::Found : LocalPlanStatus::Blocked;
  }
  return result;
}

}  // namespace real::detail
