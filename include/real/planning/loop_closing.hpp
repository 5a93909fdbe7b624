#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "real/core/error.hpp"
#include "real/core/types.hpp"
#include "real/planning/astar.hpp"
#include "real/planning/pose_graph.hpp"

namespace real {

/// Options of active loop-closing (III.G, eq. 7-9).
///
/// tau(v_max) = 1 / (tau_slope * v_max + tau_offset) [nodes] is the index gap |K - k'| beyond
/// which the Heaviside factor of eq. 7 is 1: "a reciprocal of a linear function" of v_max. The
/// defaults give 28.6, 20, 13.3 and 11.1 nodes at the paper's 0.75, 1.5, 2.5 and 3.5 m/s: with
/// 1 m node spacing a loop needs about 20 m of flight between its ends at 1.5 m/s.
///
/// kappa(v_max) = kappa_slope * v_max + kappa_offset is the threshold of eq. 8 on f: "a linear
/// function" that grows with speed, because yawing at speed harms VIO more. f is
/// exp(-|dpsi|) for far nodes, so the defaults accept yaw differences below -ln(kappa):
/// 1.17, 1.05, 0.87 and 0.60 rad at 0.75, 1.5, 2.5 and 3.5 m/s.
///
/// Guard against closing the same loop again and again (both parts on by `suppress_repeats`):
///  - refractory: after a closure chosen at node K0, no closure is chosen at nodes K with
///    K - K0 <= tau (the vehicle first flies the loop and then explores on);
///  - once closed, a loop is done: a candidate k' within tau nodes of either end of an earlier
///    closure (|k' - k*| <= tau or |k' - K0| <= tau) is skipped, so flying around the block
///    again, or arriving at k*, does not close the same loop a second time.
struct LoopClosingOptions {
  bool enabled = true;           ///< false is the paper's "Ours w/o LC": nothing is ever chosen
  double r_max = 6.0;            ///< [m] candidates lie within r_max of n_K (eq. 8)
  double v_max = 1.5;            ///< [m/s] the flight speed that tau and kappa depend on
  double tau_slope = 0.02;       ///< [s/(m node)] slope inside tau's denominator
  double tau_offset = 0.02;      ///< [1/node] offset inside tau's denominator
  double kappa_slope = 0.1;      ///< [s/m] slope of kappa
  double kappa_offset = 0.2;     ///< [-] offset of kappa
  bool suppress_repeats = true;  ///< the guard described above

  void validate() const {
    detail::requirePositive(r_max, "LoopClosingOptions.r_max");
    detail::requirePositive(v_max, "LoopClosingOptions.v_max");
    detail::requireNonNegative(tau_slope, "LoopClosingOptions.tau_slope");
    detail::requireNonNegative(tau_offset, "LoopClosingOptions.tau_offset");
    detail::require(tau_slope * v_max + tau_offset > 0.0,
                    "LoopClosingOptions.tau_slope * v_max + tau_offset must be > 0, got " +
                        detail::toString(tau_slope * v_max + tau_offset));
    detail::requireFinite(kappa_slope, "LoopClosingOptions.kappa_slope");
    detail::requireFinite(kappa_offset, "LoopClosingOptions.kappa_offset");
  }
  /// [nodes] tau(v_max), the reciprocal of a linear function of v_max.
  double tau() const { return 1.0 / (tau_slope * v_max + tau_offset); }
  /// kappa(v_max), a linear function of v_max.
  double kappa() const { return kappa_slope * v_max + kappa_offset; }
};

/// The likelihood of eq. 7: f = H(|K - k'| - tau) exp(-|psi_K - psi_k'|), with H(x) = 1 for
/// x > 0 and 0 otherwise, and the yaw difference wrapped to [0, pi].
inline double loopLikelihood(std::size_t K, double yaw_K, std::size_t k, double yaw_k, double tau) {
  const double gap = K > k ? static_cast<double>(K - k) : static_cast<double>(k - K);
  if (!(gap - tau > 0.0)) return 0.0;
  return std::exp(-std::abs(wrapAngle(yaw_K - yaw_k)));
}

/// Expected outcomes of a loop-closing step.
enum class LoopClosingStatus {
  Found,        ///< n_LC* chosen (eq. 9) and a path to it found
  Disabled,     ///< the feature is off ("Ours w/o LC")
  Refractory,   ///< a closure was chosen within the last tau nodes (repeat guard)
  NoCandidate,  ///< N_K^LC (eq. 8) is empty, or every member was already closed
  Unreachable,  ///< candidates exist but none is connected to n_K in the graph
};

/// The value's name, e.g. "found" (static storage).
inline const char* toString(LoopClosingStatus value) {
  switch (value) {
    case LoopClosingStatus::Found: return "found";
    case LoopClosingStatus::Disabled: return "disabled";
    case LoopClosingStatus::Refractory: return "refractory";
    case LoopClosingStatus::NoCandidate: return "no-candidate";
    case LoopClosingStatus::Unreachable: return "unreachable";
  }
  return "unknown";
}

/// Why an earlier node within r_max was or was not chosen.
enum class LoopCandidateVerdict {
  Accepted,          ///< in N_K^LC (f > kappa)
  GeodesicallyNear,  ///< |K - k'| <= tau: H = 0
  BelowThreshold,    ///< f <= kappa (yaw too different)
  AlreadyClosed,     ///< within tau of either end of an earlier closure (repeat guard)
};

/// The value's name, e.g. "accepted" (static storage).
inline const char* toString(LoopCandidateVerdict value) {
  switch (value) {
    case LoopCandidateVerdict::Accepted: return "accepted";
    case LoopCandidateVerdict::GeodesicallyNear: return "geodesically-near";
    case LoopCandidateVerdict::BelowThreshold: return "below-threshold";
    case LoopCandidateVerdict::AlreadyClosed: return "already-closed";
  }
  return "unknown";
}

struct LoopCandidate {
  std::size_t node = 0;       ///< k'
  double distance = 0.0;      ///< [m] |p_K - p_k'|
  double yaw_difference = 0.0;  ///< [rad] |wrap(psi_K - psi_k')|
  double likelihood = 0.0;    ///< f of eq. 7
  LoopCandidateVerdict verdict = LoopCandidateVerdict::GeodesicallyNear;
};

/// The result of a loop-closing step at a new node n_K.
struct LoopClosingResult {
  LoopClosingStatus status = LoopClosingStatus::NoCandidate;
  std::size_t current_node = 0;  ///< K
  std::size_t target_node = 0;   ///< n_LC* (when Found)
  double target_yaw = 0.0;       ///< [rad] psi of n_LC*: the yaw to hold on arrival
  GraphPath path;                ///< xi_LC from n_K to n_LC* (A*)
  std::vector<LoopCandidate> candidates;  ///< every earlier node within r_max, by index
};

/// Active loop-closing (III.G). Stateless apart from the repeat guard's memory of chosen
/// closures, which select() records and evaluate() only reads.
class LoopClosingSelector {
 public:
  explicit LoopClosingSelector(const LoopClosingOptions& options = {})
      : options_((options.validate(), options)) {}

  const LoopClosingOptions& options() const { return options_; }

  /// Eq. 7-9 at node K of `graph` without recording anything. Throws for a bad index.
  LoopClosingResult evaluate(const PoseGraph& graph, std::size_t K) const {
    const PoseNode& nK = graph.node(K);
    LoopClosingResult out;
    out.current_node = K;
    if (!options_.enabled) {
      out.status = LoopClosingStatus::Disabled;
      return out;
    }
    const double tau = options_.tau();
    const double kappa = options_.kappa();
    if (options_.suppress_repeats && !closed_at_.empty() &&
        static_cast<double>(K) - static_cast<double>(closed_at_.back()) <= tau) {
      out.status = LoopClosingStatus::Refractory;
      return out;
    }
    std::vector<std::size_t> accepted;
    for (std::size_t k : graph.nodesWithin(nK.p_W, options_.r_max)) {
      if (k >= K) continue;  // N_{K-1}: earlier nodes only
      const PoseNode& n = graph.node(k);
      LoopCandidate c;
      c.node = k;
      c.distance = (n.p_W - nK.p_W).norm();
      c.yaw_difference = std::abs(wrapAngle(nK.yaw - n.yaw));
      c.likelihood = loopLikelihood(K, nK.yaw, k, n.yaw, tau);  // eq. 7
      if (c.likelihood == 0.0) {
        c.verdict = LoopCandidateVerdict::GeodesicallyNear;
      } else if (!(c.likelihood > kappa)) {  // eq. 8
        c.verdict = LoopCandidateVerdict::BelowThreshold;
      } else if (options_.suppress_repeats && alreadyClosed(k, tau)) {
        c.verdict = LoopCandidateVerdict::AlreadyClosed;
      } else {
        c.verdict = LoopCandidateVerdict::Accepted;
        accepted.push_back(out.candidates.size());
      }
      out.candidates.push_back(c);
    }
    if (accepted.empty()) {
      out.status = LoopClosingStatus::NoCandidate;
      return out;
    }
    // Eq. 9: argmax f; ties go to the older node (longer loop). An unreachable maximum gives
    // way to the next one.
    std::stable_sort(accepted.begin(), accepted.end(), [&](std::size_t a, std::size_t b) {
      return out.candidates[a].likelihood > out.candidates[b].likelihood;
    });
    for (std::size_t i : accepted) {
      GraphPath path = findPath(graph, K, out.candidates[i].node);
      if (path.status != PathStatus::Found) continue;
      out.status = LoopClosingStatus::Found;
      out.target_node = out.candidates[i].node;
      out.target_yaw = graph.node(out.target_node).yaw;
      out.path = std::move(path);
      return out;
    }
    out.status = LoopClosingStatus::Unreachable;
    return out;
  }

  /// Records a closure the caller is flying, for the repeat guard. Call it once the flight to
  /// `closure.target_node` was found: a closure that cannot be flown must not make the next
  /// candidates refractory or "already closed". Ignores a result that is not Found.
  void commit(const LoopClosingResult& closure) {
    if (closure.status != LoopClosingStatus::Found) return;
    closed_at_.push_back(closure.current_node);
    closed_targets_.push_back(closure.target_node);
  }
  /// evaluate() and commit() in one, for a caller that always flies what is found.
  LoopClosingResult select(const PoseGraph& graph, std::size_t K) {
    LoopClosingResult out = evaluate(graph, K);
    commit(out);
    return out;
  }

  /// Forget every recorded closure.
  void reset() {
    closed_at_.clear();
    closed_targets_.clear();
  }
  /// Targets n_LC* chosen so far, in order, and the nodes n_K they were chosen at.
  const std::vector<std::size_t>& closedTargets() const { return closed_targets_; }
  const std::vector<std::size_t>& closedAt() const { return closed_at_; }

 private:
  bool alreadyClosed(std::size_t k, double tau) const {
    const auto near = [&](std::size_t t) {
      const double gap = k > t ? static_cast<double>(k - t) : static_cast<double>(t - k);
      return gap <= tau;
    };
    return std::any_of(closed_targets_.begin(), closed_targets_.end(), near) ||
           std::any_of(closed_at_.begin(), closed_at_.end(), near);
  }

  LoopClosingOptions options_;
  std::vector<std::size_t> closed_at_;
  std::vector<std::size_t> closed_targets_;
};

}  // namespace real
