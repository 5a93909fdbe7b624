#include "real/planning/local_planner.hpp"

#include <cmath>
#include <limits>

#include "real/core/error.hpp"
#include "score_matrix.hpp"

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

namespace {

/// The score matrix's view of a PeacockSamples (validated by the caller).
class SamplesSource {
 public:
  explicit SamplesSource(const PeacockSamples& s) : s_(s) {}
  int rows() const { return s_.pitch_count; }
  int cols() const { return s_.yaw_count; }
  int seconds() const { return s_.second_count; }
  double reach() const { return s_.sample_reach; }
  Aabb region() const { return sampleBounds(s_); }
  detail::PointBlock first(std::size_t e) const { return block(s_.first[e].points_W); }
  double yawChange(std::size_t e) const { return s_.first[e].yaw_change; }
  double peakYawRate(std::size_t e) const { return s_.first[e].peak_yaw_rate; }
  detail::PointBlock second(std::size_t e, int b) const {
    return block(s_.second_points_W[e * static_cast<std::size_t>(s_.second_count) +
                                    static_cast<std::size_t>(b)]);
  }

 private:
  static detail::PointBlock block(const std::vector<Vec3>& points) {
    return detail::PointBlock(points.front().data(), 3, static_cast<Eigen::Index>(points.size()));
  }
  const PeacockSamples& s_;
};

}  // namespace

LocalPlanResult LocalPlanner::plan(const MapView& map, const PeacockSamples& bank,
                                   const std::vector<Vec3>& f_new_W,
                                   const FrontierInViewQuery& f_map_in_view) const {
  bank.validate();
  detail::validatePlanInputs(f_new_W, f_map_in_view);
  SamplesSource source(bank);
  return detail::scoreBank(options_, map, source, f_new_W, f_map_in_view);
}

const char* toString(LocalPlanStatus status) {
  switch (status) {
    case LocalPlanStatus::Found: return "found";
    case LocalPlanStatus::CollisionAhead: return "collision-ahead";
    case LocalPlanStatus::DeadEnd: return "dead-end";
    case LocalPlanStatus::Blocked: return "blocked";
  }
  return "unknown";
}

}  // namespace real
