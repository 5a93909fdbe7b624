#include "real/planning/local_planner.hpp"

#include <cmath>
#include <limits>

#include "real/core/error.hpp"
#include "sphere_checker.hpp"

namespace real {

// Why the sphere checks miss nothing (exactness at voxel level).
//
// Let s_0 .. s_n be the samples of one trajectory curve c, s_0 = c(start), s_n = c(end), and let
// h = sample_reach: every point p of c has a sample s with |p - s| <= h (PeacockSamples; for a
// polynomial step samplesFromBank derives h from the chord and the acceleration, for a curve
// with arc length <= g between samples h = g / 2 since the nearer sample is <= g / 2 away along
// the arc). Now take any voxel whose closed cube Q comes within the vehicle radius r of p.
// Distance to a set is 1-Lipschitz, so
//     dist(s, Q) <= |s - p| + dist(p, Q) <= h + r = R.
// A sphere test (detail::SphereChecker, or MapView::isSphereFree with
// use_map_sphere_queries) returns true only if every voxel whose closed cube is within R of s is
// known Free inside V (map_view.hpp's definition), so Q is Free. Hence: all sample spheres free => every
// voxel within r of every point of c is Free, i.e. no occupied or unknown voxel is missed.
// PeacockSamples::validate() rejects a reach below half a chord between samples (a necessary
// condition: the curve passes near the chord's midpoint). R also gets 1e-9 m so that rounding
// in the distance arithmetic can only make the test stricter.

void LocalPlannerOptions::validate() const {
  detail::requireNonNegative(gamma, "LocalPlannerOptions.gamma");
  detail::requirePositive(lambda, "LocalPlannerOptions.lambda");
  detail::requirePositive(vehicle_radius, "LocalPlannerOptions.vehicle_radius");
  detail::requirePositive(yaw_rate_max, "LocalPlannerOptions.yaw_rate_max");
}

namespace {

/// `what()` names the trajectory; it is called only to build a message.
template <typename Name>
void validatePoints(const std::vector<Vec3>& points, double reach, const Name& what) {
  if (points.size() < 2) {
    throw Error(what() + " must hold at least 2 samples, got " + std::to_string(points.size()));
  }
  // Messages are built only on failure: this runs over every sample of every plan.
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!points[k].allFinite()) {
      detail::requireFinite(points[k], what() + " sample " + std::to_string(k));
    }
    if (k == 0) continue;
    const double chord = (points[k] - points[k - 1]).norm();
    // The 1e-9 m slack absorbs rounding of a reach computed from the same samples.
    if (!(chord <= 2.0 * reach + 1e-9)) {
      throw Error(what() + ": samples " + std::to_string(k - 1) + " and " + std::to_string(k) +
                  " are " + detail::toString(chord) +
                  " m apart, more than twice PeacockSamples.sample_reach " +
                  detail::toString(reach));
    }
  }
}

/// [m] Margin of the look-ahead ball (see samplesFree); 0.3 m measured fastest of 0.15, 0.3 and
/// 0.45 in BM_LocalPlannerScore.
constexpr double kLookAhead = 0.3;

/// Are the balls of radius R at samples [from, end) of one trajectory all free? Stops at the
/// first blocked one. Same answer as testing each ball, with fewer tests: when the ball of
/// radius R + kLookAhead at s_k is free, so is the R-ball of every s_j with |s_j - s_k| <=
/// kLookAhead (a voxel within R of s_j is within R + kLookAhead of s_k), and those are skipped.
/// After a look-ahead ball fails, the following samples are tested one by one until the
/// trajectory has moved kLookAhead away (an obstacle that near would fail it again).
bool samplesFree(detail::SphereChecker& spheres, const std::vector<Vec3>& points,
                 std::size_t from, double R) {
  std::size_t k = from;
  while (k < points.size()) {
    if (spheres.isFree(points[k], R + kLookAhead)) {
      const Vec3& c = points[k];
      for (++k; k < points.size() && (points[k] - c).squaredNorm() <= kLookAhead * kLookAhead;) ++k;
      continue;
    }
    const Vec3 c = points[k];
    for (; k < points.size() && (points[k] - c).squaredNorm() <= kLookAhead * kLookAhead; ++k) {
      if (!spheres.isFree(points[k], R)) return false;
    }
  }
  return true;
}

/// The bounding box of every sample of the bank.
Aabb sampleBounds(const PeacockSamples& bank) {
  Aabb box{bank.first.front().points_W.front(), bank.first.front().points_W.front()};
  const auto grow = [&](const std::vector<Vec3>& points) {
    for (const Vec3& p : points) {
      box.min = box.min.cwiseMin(p);
      box.max = box.max.cwiseMax(p);
    }
  };
  for (const auto& f : bank.first) grow(f.points_W);
  for (const auto& s : bank.second_points_W) grow(s);
  return box;
}

}  // namespace

void PeacockSamples::validate() const {
  detail::require(pitch_count >= 1, "PeacockSamples.pitch_count must be >= 1, got " +
                                        std::to_string(pitch_count));
  detail::require(yaw_count >= 1,
                  "PeacockSamples.yaw_count must be >= 1, got " + std::to_string(yaw_count));
  detail::require(second_count >= 1, "PeacockSamples.second_count must be >= 1, got " +
                                         std::to_string(second_count));
  detail::requirePositive(sample_reach, "PeacockSamples.sample_reach");
  const std::size_t entries = static_cast<std::size_t>(entryCount());
  detail::require(first.size() == entries,
                  "PeacockSamples.first must hold pitch_count * yaw_count = " +
                      std::to_string(entries) + " entries, got " + std::to_string(first.size()));
  const std::size_t seconds = entries * static_cast<std::size_t>(second_count);
  detail::require(second_points_W.size() == seconds,
                  "PeacockSamples.second_points_W must hold " + std::to_string(seconds) +
                      " second steps, got " + std::to_string(second_points_W.size()));
  const auto name = [](const char* field, std::size_t k) {
    return std::string("PeacockSamples.") + field + "[" + std::to_string(k) + "]";
  };
  for (std::size_t e = 0; e < entries; ++e) {
    const FirstStepSamples& f = first[e];
    validatePoints(f.points_W, sample_reach, [&] { return name("first", e) + ".points_W"; });
    if (!std::isfinite(f.yaw_change)) {
      detail::requireFinite(f.yaw_change, name("first", e) + ".yaw_change");
    }
    if (!(f.peak_yaw_rate >= 0.0) || !std::isfinite(f.peak_yaw_rate)) {
      detail::requireNonNegative(f.peak_yaw_rate, name("first", e) + ".peak_yaw_rate");
    }
  }
  for (std::size_t k = 0; k < seconds; ++k) {
    validatePoints(second_points_W[k], sample_reach, [&] { return name("second_points_W", k); });
  }
}

LocalPlanner::LocalPlanner(const LocalPlannerOptions& options) : options_(options) {
  options_.validate();
}

LocalPlanResult LocalPlanner::plan(const MapView& map, const PeacockSamples& bank,
                                   const std::vector<Vec3>& f_new_W,
                                   const FrontierInViewQuery& f_map_in_view) const {
  bank.validate();
  for (std::size_t k = 0; k < f_new_W.size(); ++k) {
    detail::requireFinite(f_new_W[k], "LocalPlanner::plan F_new cell " + std::to_string(k));
  }
  detail::require(static_cast<bool>(f_map_in_view),
                  "LocalPlanner::plan needs an f_map_in_view callback, got an empty one");

  const int rows = bank.pitch_count, cols = bank.yaw_count, B = bank.second_count;
  const double radius = options_.vehicle_radius + bank.sample_reach + 1e-9;

  LocalPlanResult result;
  result.Lambda = Eigen::MatrixXd::Zero(rows, cols);
  result.Gamma = Eigen::MatrixXd::Ones(rows, cols);
  result.clear_second_steps = Eigen::MatrixXi::Zero(rows, cols);
  result.frontier_cells = Eigen::MatrixXi::Zero(rows, cols);
  result.states.assign(static_cast<std::size_t>(rows * cols), EntryState::FirstStepBlocked);

  // Λ: collision matrix. The start sample is shared by every first step (the current position):
  // it is checked once and skipped wherever it recurs exactly.
  const Vec3 start_W = bank.first.front().points_W.front();
  detail::SphereChecker spheres(map, radius + kLookAhead, sampleBounds(bank),
                               options_.use_map_sphere_queries);
  const bool start_free = spheres.isFree(start_W, radius);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const std::size_t e = static_cast<std::size_t>(i * cols + j);
      const FirstStepSamples& first = bank.first[e];
      if (first.peak_yaw_rate > options_.yaw_rate_max) {
        result.states[e] = EntryState::YawRateExceeded;
        continue;
      }
      const bool shares_start = first.points_W.front() == start_W;
      if (shares_start && !start_free) continue;  // FirstStepBlocked
      if (!samplesFree(spheres, first.points_W, shares_start ? 1 : 0, radius)) {
        continue;  // FirstStepBlocked; its second steps cannot count
      }
      const Vec3& end_W = first.points_W.back();
      int clear = 0;
      for (int b = 0; b < B; ++b) {
        const auto& second = bank.second_points_W[e * static_cast<std::size_t>(B) +
                                                  static_cast<std::size_t>(b)];
        const std::size_t from = second.front() == end_W ? 1 : 0;
        if (samplesFree(spheres, second, from, radius)) ++clear;
      }
      result.clear_second_steps(i, j) = clear;
      result.Lambda(i, j) = options_.lambda * clear;
      result.states[e] = clear > 0 ? EntryState::Clear : EntryState::NoClearSecondStep;
    }
  }

  result.sphere_checks = spheres.checks();

  // Γ: every F_new cell votes for the first step whose end point is nearest (brute force over
  // the few dozen ends; ties go to the lowest linear index).
  for (const Vec3& p_f : f_new_W) {
    double best = std::numeric_limits<double>::infinity();
    int best_e = 0;
    for (int e = 0; e < rows * cols; ++e) {
      const double d2 = (bank.first[static_cast<std::size_t>(e)].points_W.back() - p_f)
                            .squaredNorm();
      if (d2 < best) {
        best = d2;
        best_e = e;
      }
    }
    ++result.frontier_cells(best_e / cols, best_e % cols);
  }
  result.Gamma.array() += options_.gamma * result.frontier_cells.cast<double>().array();

  // G_L = Λ ⊙ Γ, eq. (5), and its argmax with smooth deterministic ties.
  result.G_L = result.Lambda.cwiseProduct(result.Gamma);
  double best_score = 0.0, best_yaw = 0.0, best_climb = 0.0;
  for (int e = 0; e < rows * cols; ++e) {
    const int i = e / cols, j = e % cols;
    const double score = result.G_L(i, j);
    if (!(score > 0.0)) continue;
    const FirstStepSamples& first = bank.first[static_cast<std::size_t>(e)];
    const double yaw = std::abs(first.yaw_change);
    const double climb = std::abs(first.points_W.back().z() - first.points_W.front().z());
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
      result.status = LocalPlanStatus::TrajectoryChosen;
    }
  } else {
    result.status = result.chosen ? LocalPlanStatus::TrajectoryChosen : LocalPlanStatus::Blocked;
  }
  return result;
}

std::string toString(LocalPlanStatus status) {
  switch (status) {
    case LocalPlanStatus::TrajectoryChosen: return "TrajectoryChosen";
    case LocalPlanStatus::CollisionAhead: return "CollisionAhead";
    case LocalPlanStatus::DeadEnd: return "DeadEnd";
    case LocalPlanStatus::Blocked: return "Blocked";
  }
  return "unknown";
}

}  // namespace real
