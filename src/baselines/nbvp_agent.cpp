// The receding-horizon next-best-view baseline (Bircher et al. 2016) as a simulator agent: grow
// an RRT in known free space, fly the first edge of the branch of most gain, repeat.
#include <algorithm>
#include <vector>

#include "baseline_agent.hpp"
#include "real/baselines/agents.hpp"

namespace real::sim {

namespace {

class NbvpAgent final : public detail::BaselineAgent {
 public:
  explicit NbvpAgent(const NbvpOptions& options)
      : BaselineAgent((options.validate(), options.vehicle)), options_(options), sampler_(options.seed) {}

  std::string name() const override { return "nbvp"; }

  AgentStep plan(const FlatState& s) override {
    s.validate("nbvp plan state");
    if (!started_ && startup(s)) return step("startup", trajectory_.endTime());
    if (finished_) {
      AgentStep st = step("finished", s.time + 1.0);
      st.finished = true;
      return st;
    }
    const bool corrected = takeCorrection();
    if (corrected && continueTurnAfterCorrection(s)) return step(mode_, trajectory_.endTime(), "pose-correction");
    if (corrected || (!trajectory_.empty() && s.time < trajectory_.endTime() - 1e-9)) {
      if (!corrected && restClear(s.time)) {
        return step(mode_, std::min(trajectory_.endTime(), s.time + vehicle_.check_period));
      }
      // The edge is no longer clear (the map changed) or in the old frame (a pose correction):
      // stop, then grow a new tree from rest.
      remaining_.clear();
      const std::optional<Trajectory> b = clearBrake(map_, s, vehicle_);
      trajectory_ = b ? *b : Trajectory::hover(s.p_W, s.yaw, s.time);
      return step(mode_, recheckTime(s.time), corrected ? "pose-correction" : "path-blocked");
    }
    return grow(s);
  }

  void graph(std::vector<Vec3>& nodes, std::vector<std::pair<int, int>>& edges) const override {
    nodes = flown_;  // the tree roots, one per iteration, joined in order
    edges.clear();
    for (std::size_t k = 1; k < flown_.size(); ++k) edges.emplace_back(static_cast<int>(k - 1), static_cast<int>(k));
  }

 private:
  AgentStep grow(const FlatState& s) {
    const NbvTree tree = growNbvTree(map_, s, remaining_, sampler_, options_);
    mode_ = "nbvp";
    if (tree.status == NbvStatus::NoGain) {
      finished_ = true;
      trajectory_ = Trajectory::hover(s.p_W, s.yaw, s.time);
      AgentStep st = step("finished", s.time + 1.0, "no-gain");
      st.finished = true;
      return st;
    }
    if (tree.status == NbvStatus::Stuck) {
      // No clear edge from here and no gain in view: look around (the published planner would
      // sample on; the simulator's stuck rule ends a run that makes no progress).
      remaining_.clear();
      if (const std::optional<Trajectory> e = escape(s)) {
        trajectory_ = *e;  // not clear at the full radius by construction: flown to its end
        return step(mode_, trajectory_.endTime(), "escape");
      }
      trajectory_ = Trajectory::hoverTurn(s.p_W, s.yaw, wrapAngle(s.yaw + 1.0), vehicle_.yaw_rate_max, s.time);
      if (trajectory_.empty()) trajectory_ = Trajectory::hover(s.p_W, s.yaw, s.time);
      return step(mode_, trajectory_.endTime(), "tree-stuck");
    }
    const std::vector<int> branch = tree.bestBranch();
    const NbvNode& next = tree.nodes[static_cast<std::size_t>(branch.front())];
    remaining_.clear();
    for (std::size_t k = 1; k < branch.size(); ++k) remaining_.push_back(tree.nodes[static_cast<std::size_t>(branch[k])]);
    Trajectory t = straightFlight(s.p_W, s.yaw, next.p_W, next.yaw, s.time, vehicle_.v_max, vehicle_.yaw_rate_max,
                                  vehicle_.leg_acceleration_max);
    if (!isTrajectoryClear(map_, t, vehicle_.vehicle_radius, vehicle_.sample_spacing)) {
      remaining_.clear();
      t = Trajectory::hover(s.p_W, s.yaw, s.time);
    }
    trajectory_ = t;
    flown_.push_back(s.p_W);
    return step(mode_, recheckTime(s.time));
  }

  /// The next plan of a flight or a brake: its rest is re-checked against the growing map every
  /// check_period (docs/baselines.md). Waiting for the end of the edge instead flew edges of
  /// several seconds blind to the walls seen on the way.
  double recheckTime(double now) const { return std::min(trajectory_.endTime(), now + vehicle_.check_period); }

  NbvpOptions options_;
  NbvSampler sampler_;
  std::vector<NbvNode> remaining_;  ///< the rest of the last best branch
  std::vector<Vec3> flown_;
  std::string mode_ = "startup";
  bool finished_ = false;
};

}  // namespace

std::unique_ptr<Agent> makeNbvpAgent(const NbvpOptions& options) { return std::make_unique<NbvpAgent>(options); }

}  // namespace real::sim
