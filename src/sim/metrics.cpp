#include "real/sim/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "real/core/error.hpp"

namespace real::sim {

void MetricsOptions::validate() const {
  real::detail::requirePositive(stuck_time, "MetricsOptions.stuck_time");
  real::detail::requireNonNegative(min_progress, "MetricsOptions.min_progress");
}

double percentile(std::vector<double> samples, double q) {
  real::detail::require(!samples.empty(), "percentile of no samples");
  real::detail::require(q >= 0.0 && q <= 100.0, "percentile q must lie in [0, 100], got " + real::detail::toString(q));
  for (double s : samples) real::detail::requireFinite(s, "percentile sample");
  const double rank = q / 100.0 * static_cast<double>(samples.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const double frac = rank - static_cast<double>(lo);
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(lo), samples.end());
  const double a = samples[lo];
  if (frac == 0.0 || lo + 1 == samples.size()) return a;
  const double b = *std::min_element(samples.begin() + static_cast<std::ptrdiff_t>(lo) + 1, samples.end());
  return a + frac * (b - a);
}

LatencyStats latencyStats(const std::vector<double>& samples_ms) {
  LatencyStats s;
  s.count = samples_ms.size();
  if (samples_ms.empty()) return s;
  s.p50_ms = percentile(samples_ms, 50.0);
  s.p99_ms = percentile(samples_ms, 99.0);
  double sum = 0.0;
  for (double v : samples_ms) sum += v;
  s.mean_ms = sum / static_cast<double>(samples_ms.size());
  s.max_ms = *std::max_element(samples_ms.begin(), samples_ms.end());
  return s;
}

MetricsRecorder::MetricsRecorder(double explorable_volume_m3, double start_time, const MetricsOptions& options)
    : options_(options), explorable_volume_m3_(explorable_volume_m3), start_time_(start_time) {
  options.validate();
  real::detail::requireNonNegative(explorable_volume_m3, "MetricsRecorder explorable_volume_m3");
  real::detail::requireFinite(start_time, "MetricsRecorder start_time");
  last_coverage_time_ = last_pose_time_ = last_path_time_ = last_event_time_ = start_time;
  progress_time_ = start_time;
}

void MetricsRecorder::requireTime(double t, double& last, const char* what) const {
  real::detail::requireFinite(t, std::string("MetricsRecorder::") + what + " t");
  real::detail::require(t >= last, std::string("MetricsRecorder::") + what + " t = " + real::detail::toString(t) +
                                 " lies before the previous record at " + real::detail::toString(last));
  last = t;
}

void MetricsRecorder::recordCoverage(double t, double coverage, double explored_volume_m3,
                                     std::optional<double> known_fraction) {
  real::detail::require(coverage >= 0.0 && coverage <= 1.0,
                  "MetricsRecorder::recordCoverage coverage must lie in [0, 1], got " + real::detail::toString(coverage));
  if (known_fraction) {
    // A voxel labelled right is labelled: known below coverage is a caller's bug.
    real::detail::require(*known_fraction >= coverage && *known_fraction <= 1.0,
                          "MetricsRecorder::recordCoverage known_fraction must lie in [coverage, 1] = [" +
                              real::detail::toString(coverage) + ", 1], got " + real::detail::toString(*known_fraction));
  }
  real::detail::requireNonNegative(explored_volume_m3, "MetricsRecorder::recordCoverage explored_volume_m3");
  requireTime(t, last_coverage_time_, "recordCoverage");
  coverage_ = coverage;
  explored_volume_m3_ = explored_volume_m3;
  known_fraction_ = known_fraction.value_or(0.0);
  free_as_occupied_ = occupied_as_free_ = 0.0;
  // Each measure is compared with its own value at its last progress, so that a coverage
  // oscillating under drift does not count, and neither does a known fraction creeping up by
  // less than min_progress at a time.
  const bool covered_more = coverage > 0.0 && coverage >= progress_coverage_ + options_.min_progress;
  const bool knows_more = known_fraction && *known_fraction > 0.0 &&
                          *known_fraction >= progress_known_ + options_.min_progress;
  if (covered_more) progress_coverage_ = coverage;
  if (knows_more) progress_known_ = *known_fraction;
  if (covered_more || knows_more) progress_time_ = t;
  if (!t90_ && coverage >= 0.90) t90_ = t;
  if (!t95_ && coverage >= 0.95) t95_ = t;
  if (!t99_ && coverage >= 0.99) t99_ = t;
}

void MetricsRecorder::recordCoverage(double t, const Coverage& c) {
  recordCoverage(t, c.coverage, c.explored_volume_m3, c.known_fraction);
  if (c.total == 0) return;
  const double total = static_cast<double>(c.total);
  free_as_occupied_ = static_cast<double>(c.free_as_occupied) / total;
  occupied_as_free_ = static_cast<double>(c.occupied_as_free) / total;
}

void MetricsRecorder::recordPose(double t, const Vec3& p_true_W, const Vec3& p_est_W) {
  real::detail::requireFinite(p_true_W, "MetricsRecorder::recordPose p_true_W");
  real::detail::requireFinite(p_est_W, "MetricsRecorder::recordPose p_est_W");
  requireTime(t, last_pose_time_, "recordPose");
  squared_error_sum_ += (p_est_W - p_true_W).squaredNorm();
  ++pose_samples_;
}

void MetricsRecorder::recordPathLength(double t, double path_length_m) {
  real::detail::requireNonNegative(path_length_m, "MetricsRecorder::recordPathLength path_length_m");
  requireTime(t, last_path_time_, "recordPathLength");
  path_length_ = path_length_m;
}

void MetricsRecorder::recordPlanning(const std::string& mode, double ms) {
  real::detail::requireNonNegative(ms, "MetricsRecorder::recordPlanning ms");
  planning_ms_[mode].push_back(ms);
}

void MetricsRecorder::recordCollision(double t) {
  requireTime(t, last_event_time_, "recordCollision");
  ++collisions_;
}

void MetricsRecorder::recordLoopClosure(double t, bool active) {
  requireTime(t, last_event_time_, "recordLoopClosure");
  ++loop_closures_;
  if (active) ++loop_closures_active_;
}

void MetricsRecorder::recordFinished(double t) {
  requireTime(t, last_event_time_, "recordFinished");
  if (!finished_) finished_ = t;
}

bool MetricsRecorder::stuck(double t) const { return t - progress_time_ >= options_.stuck_time; }

Metrics MetricsRecorder::summary(double end_time) const {
  real::detail::requireFinite(end_time, "MetricsRecorder::summary end_time");
  const double latest = std::max({last_coverage_time_, last_pose_time_, last_path_time_, last_event_time_});
  real::detail::require(end_time >= latest, "MetricsRecorder::summary end_time = " + real::detail::toString(end_time) +
                                          " lies before the last record at " + real::detail::toString(latest));
  Metrics m;
  m.exploration_time_s = finished_ ? std::optional<double>(*finished_ - start_time_) : std::nullopt;
  const auto since = [&](const std::optional<double>& t) {
    return t ? std::optional<double>(*t - start_time_) : std::nullopt;
  };
  m.t90_s = since(t90_);
  m.t95_s = since(t95_);
  m.t99_s = since(t99_);
  m.coverage = coverage_;
  m.known_fraction = known_fraction_;
  m.free_as_occupied = free_as_occupied_;
  m.occupied_as_free = occupied_as_free_;
  m.explorable_volume_m3 = explorable_volume_m3_;
  m.explored_volume_m3 = explored_volume_m3_;
  m.path_length_m = path_length_;
  m.sim_time_s = end_time - start_time_;
  m.mean_speed_mps = m.sim_time_s > 0.0 ? path_length_ / m.sim_time_s : 0.0;
  m.collisions = collisions_;
  m.stuck = !finished_ && stuck(end_time);
  if (pose_samples_ > 0) m.pose_rmse_m = std::sqrt(squared_error_sum_ / static_cast<double>(pose_samples_));
  m.loop_closures = loop_closures_;
  m.loop_closures_active = loop_closures_active_;
  m.loop_closures_passive = loop_closures_ - loop_closures_active_;
  for (const auto& [mode, samples] : planning_ms_) m.planning_latency[mode] = latencyStats(samples);
  return m;
}

void MetricsRecorder::fill(RunRecord& record, double end_time) const {
  const Metrics m = summary(end_time);
  record.exploration_time_s = m.exploration_time_s;
  record.t90_s = m.t90_s;
  record.t95_s = m.t95_s;
  record.t99_s = m.t99_s;
  record.coverage = m.coverage;
  record.known_fraction = m.known_fraction;
  record.free_as_occupied = m.free_as_occupied;
  record.occupied_as_free = m.occupied_as_free;
  record.explorable_volume_m3 = m.explorable_volume_m3;
  record.explored_volume_m3 = m.explored_volume_m3;
  record.path_length_m = m.path_length_m;
  record.mean_speed_mps = m.mean_speed_mps;
  record.collisions = m.collisions;
  record.pose_rmse_m = m.pose_rmse_m;
  record.loop_closures = m.loop_closures;
  record.loop_closures_active = m.loop_closures_active;
  record.loop_closures_passive = m.loop_closures_passive;
  record.sim_time_s = m.sim_time_s;
  record.local_planning_ms.clear();
  record.global_planning_ms.clear();
  for (const auto& [mode, samples] : planning_ms_) {
    auto& into = mode == "local" ? record.local_planning_ms : record.global_planning_ms;
    into.insert(into.end(), samples.begin(), samples.end());
  }
  using Outcome = RunRecord::Outcome;
  record.outcome = m.collisions > 0 ? Outcome::Collision
                   : m.exploration_time_s ? Outcome::Complete
                   : m.stuck ? Outcome::Stuck
                             : Outcome::Timeout;
}

}  // namespace real::sim
