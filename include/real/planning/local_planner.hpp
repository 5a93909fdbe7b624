#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/trajectory/peacock_bank.hpp"

namespace real {

/// Options of the local exploration planner (section III.E).
///
/// Why the defaults: G_L(i, j) = Λ(i, j) Γ(i, j) = λ n_c (1 + γ n_f), with n_c the number of
/// clear second steps of entry (i, j) and n_f the number of F_new cells whose nearest first-step
/// end is that entry's. λ multiplies every entry alike, so it never changes the argmax; it is
/// kept (default 1, so Λ reads as "clear continuations") for fidelity with the paper and for
/// drawing. The priority between frontier and safety is set by γ relative to Γ's initial 1:
/// γ -> 0 picks the entry with the most clear continuations, large γ the largest n_c · n_f.
/// γ = 1 makes a single frontier cell count as much as the initial 1, so with the few hundred
/// F_new cells of a frame the frontier decides among safe entries, while an entry with fewer
/// clear continuations must see proportionally more frontier to win (3 clear with 40 cells beats
/// 5 clear with 20). Safety itself is not traded: a blocked first step has Λ = 0 whatever γ is.
struct LocalPlannerOptions {
  double gamma = 1.0;           ///< [-] Γ increment per F_new cell (eq. 5); >= 0
  double lambda = 1.0;          ///< [-] Λ increment per clear second step (eq. 5); > 0
  double vehicle_radius = 0.4;  ///< [m] every trajectory point keeps this clearance; > 0
  /// [rad/s] ψ̇_max of Table I. An entry whose first step needs a faster turn
  /// (FirstStepSamples::peak_yaw_rate > yaw_rate_max) is not flyable with the camera looking
  /// along the velocity, so it is treated like a blocked one: Λ = 0, state YawRateExceeded,
  /// never chosen, and not collision-checked (it cannot win, checking it would only cost time).
  double yaw_rate_max = 1.0;
  /// How sample spheres are checked; both give the same answer (map_view.hpp's definition).
  /// false: each voxel near the bank is read once with MapView::occupancy into a local array
  /// and every sphere is tested there (fast for any backend whose voxel read is cheap).
  /// true: MapView::isSphereFree per sample (for a backend with a faster sphere query of its own,
  /// e.g. a distance field).
  bool use_map_sphere_queries = false;

  /// Throws real::Error naming the first bad field and its value.
  void validate() const;
};

/// One first-step trajectory (i, j) of the placed bank, as the planner needs it. World frame.
struct FirstStepSamples {
  /// Samples along the step, the start (current position) first and the end point p(T) last.
  std::vector<Vec3> points_W;
  double yaw_change = 0.0;     ///< [rad] heading at the end minus the current heading
  double peak_yaw_rate = 0.0;  ///< [rad/s] largest |dψ/dt| along the step (ψ follows velocity)
};

/// The Peacock bank placed at the current state, reduced to what scoring needs: the input view
/// of LocalPlanner::plan. Entry (i, j) = pitch i, yaw j; linear index i * yaw_count + j.
struct PeacockSamples {
  int pitch_count = 0;   ///< rows of Λ, Γ, G_L
  int yaw_count = 0;     ///< columns of Λ, Γ, G_L
  int second_count = 0;  ///< second steps b per first step
  std::vector<FirstStepSamples> first;  ///< pitch_count * yaw_count, linear index as above
  /// Samples of second step (i, j, b), index (i * yaw_count + j) * second_count + b; each starts
  /// at (or next to) the end point of its first step.
  std::vector<std::vector<Vec3>> second_points_W;
  /// [m] every point of every trajectory curve lies within this distance of one of its samples
  /// (e.g. half the largest arc length between consecutive samples; half the largest chord is
  /// NOT enough on a curved step, see samplesFromBank and the proof in local_planner.cpp).
  /// Sample spheres get radius vehicle_radius + sample_reach. Must be > 0.
  double sample_reach = 0.0;

  int entryCount() const { return pitch_count * yaw_count; }
  /// Throws real::Error naming what is inconsistent: sizes, non-finite points, fewer than two
  /// samples, or two consecutive samples more than 2 sample_reach apart (then the midpoint of
  /// their chord, and so some point of the curve near it, would be out of reach).
  void validate() const;
};

/// The placed Peacock bank as PeacockSamples (every second step evaluated; for drawing, tests,
/// or a caller that edits the samples). Per first step: its samples in W, Δψ = end heading -
/// current heading, and the peak |ψ̇| of the yaw it will fly (velocity heading, or placeFrom's
/// smooth profile) over the sample instants and the midpoints between them. sample_reach is
/// maxGap() / 2 + A dt^2 / 8, with A a bound on |p''| from the coefficients and dt the sampling
/// interval: the chord bound alone would miss the bulge of a curved step between two samples.
PeacockSamples samplesFromBank(const PlacedPeacockBank& placed);

/// What the local planner found, as the flowchart of Fig. 2 needs it.
///
/// | Status            | when                                                  | caller's move   |
/// |-------------------|-------------------------------------------------------|-----------------|
/// | Found             | max G_L > 0, and F_new ≠ ∅ or some F_map cell in view  | fly `chosen`    |
/// | CollisionAhead    | trigger (b): F_new = ∅ and max G_L = 0                | global planning |
/// | DeadEnd           | trigger (a): F_new = ∅, no F_map cell in the FoV      | global planning |
/// | Blocked           | F_new ≠ ∅ but max G_L = 0: frontier seen, no safe step | global planning |
///
/// When (a) and (b) both hold, CollisionAhead is reported: it is the stronger statement (there
/// is not even a safe step to keep flying while the global planner works). Under DeadEnd,
/// `chosen` is still set when a safe entry exists. Blocked is not in the paper, which leaves the
/// case open; it is reported apart so logs can tell it from (b), and the caller treats it as
/// (b): the new frontier is in F_map by then, and the global planner reaches it over the graph.
enum class LocalPlanStatus { Found, CollisionAhead, DeadEnd, Blocked };

/// Why an entry has the Λ it has (for inspection and drawing).
enum class EntryState {
  YawRateExceeded,   ///< needs a turn faster than yaw_rate_max; Λ = 0, not checked
  FirstStepBlocked,  ///< the first step is not clear; Λ = 0
  NoClearSecondStep, ///< the first step is clear, none of its second steps is; Λ = 0
  Clear              ///< Λ = λ · (number of clear second steps) > 0
};

/// The value's name, e.g. "yaw-rate-exceeded" (static storage).
inline const char* toString(EntryState value) {
  switch (value) {
    case EntryState::YawRateExceeded: return "yaw-rate-exceeded";
    case EntryState::FirstStepBlocked: return "first-step-blocked";
    case EntryState::NoClearSecondStep: return "no-clear-second-step";
    case EntryState::Clear: return "clear";
  }
  return "unknown";
}

/// A first-step index (i = pitch, j = yaw).
struct EntryIndex {
  int pitch = 0;
  int yaw = 0;
  bool operator==(const EntryIndex& o) const { return pitch == o.pitch && yaw == o.yaw; }
};

struct LocalPlanResult {
  LocalPlanStatus status = LocalPlanStatus::CollisionAhead;
  /// argmax of G_L when max G_L > 0 (ties: least |yaw_change|, then least climb |Δz| of the end
  /// point, then lowest linear index); empty otherwise.
  std::optional<EntryIndex> chosen;
  Eigen::MatrixXd Lambda;  ///< Λ, pitch_count × yaw_count (collision matrix)
  Eigen::MatrixXd Gamma;   ///< Γ (frontier matrix)
  Eigen::MatrixXd G_L;     ///< Λ ⊙ Γ, eq. (5)
  Eigen::MatrixXi clear_second_steps;  ///< n_c per entry (0 unless state is Clear)
  Eigen::MatrixXi frontier_cells;      ///< n_f: F_new cells assigned to each entry
  std::vector<EntryState> states;      ///< per entry, linear index i * yaw_count + j
  int sphere_checks = 0;               ///< sample spheres tested (for profiling)

  EntryState state(int pitch, int yaw) const {
    return states[static_cast<std::size_t>(pitch * Lambda.cols() + yaw)];
  }
};

/// Answers "is any F_map cell inside the sensor's field of view?" (trigger a). Called at most
/// once per plan, and only when F_new is empty and some entry is safe (otherwise the answer
/// cannot change the status).
using FrontierInViewQuery = std::function<bool()>;

/// The local exploration planner of section III.E: scores every first step of the placed
/// Peacock bank by G_L = Λ ⊙ Γ (eq. 5) and picks the best one.
///
/// "Clear" means every point of the trajectory curve keeps `vehicle_radius` from every voxel
/// that is not known Free inside V (unknown is never clear). It is decided by testing the
/// sphere of radius vehicle_radius + sample_reach at every sample, in MapView's sense of
/// a free sphere, which provably misses no voxel (local_planner.cpp). Work is shared: the start point,
/// common to all first steps, is checked once; the second steps of a first step are checked
/// only when it is clear and skip their first sample when it is that first step's (checked)
/// end; every check stops at the first blocked sample.
class LocalPlanner {
 public:
  /// Throws real::Error (from LocalPlannerOptions::validate) on bad options.
  explicit LocalPlanner(const LocalPlannerOptions& options = {});

  const LocalPlannerOptions& options() const { return options_; }

  /// Scores `bank` against `map` and the frame's new frontier `f_new_W` (cell centres).
  /// Throws real::Error on an inconsistent bank, a non-finite frontier cell or an empty
  /// `f_map_in_view` callback.
  LocalPlanResult plan(const MapView& map, const PeacockSamples& bank,
                       const std::vector<Vec3>& f_new_W,
                       const FrontierInViewQuery& f_map_in_view) const;

  /// The same on the placed Peacock bank (PeacockBank::place / placeFrom): what the Explorer
  /// calls every planning step. Same result as plan(map, samplesFromBank(bank), ...), but the
  /// second steps of blocked first steps are never evaluated. Throws real::Error on a
  /// non-finite frontier cell or an empty `f_map_in_view` callback.
  LocalPlanResult plan(const MapView& map, const PlacedPeacockBank& bank,
                       const std::vector<Vec3>& f_new_W,
                       const FrontierInViewQuery& f_map_in_view) const;

 private:
  LocalPlannerOptions options_;
};

const char* toString(LocalPlanStatus status);

}  // namespace real
