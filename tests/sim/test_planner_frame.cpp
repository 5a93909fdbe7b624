// The planner's frame in simulate(): with PlannerFrame::Estimate the agent sees the
// estimator's loop-corrected pose, every loop closure reaches Agent::correctPoses(), and the
// agent replans from the corrected setpoint (simulate() checks that it does).
#include <catch2/catch.hpp>

#include <algorithm>
#include <memory>
#include <vector>

#include "small_maze.hpp"

#include "real/explorer.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/builtin_worlds.hpp"
#include "real/sim/simulation.hpp"

using real::Vec3;
using namespace real::sim;
using real::test::smallMaze;

namespace {

/// REAL's Explorer, with what simulate() hands it recorded: the camera positions of the frames
/// and the loop corrections (forwarded or, to test the guard, dropped).
class RecordingAgent final : public Agent {
 public:
  RecordingAgent(const real::ExplorerOptions& options, bool forward) : agent_(makeExplorerAgent(options)), forward_(forward) {}
  std::string name() const override { return agent_->name(); }
  void integrate(const real::DepthImage& image, const Eigen::Isometry3d& T_WC, double time) override {
    camera_W.push_back(T_WC.translation());
    agent_->integrate(image, T_WC, time);
  }
  AgentStep plan(const real::FlatState& state) override { return agent_->plan(state); }
  const real::Trajectory& trajectory() const override { return agent_->trajectory(); }
  const real::MapView& map() const override { return agent_->map(); }
  void saveMap(const std::string& path) const override { agent_->saveMap(path); }
  void correctPoses(const PoseUpdate& update) override {
    ++corrections;
    if (forward_) agent_->correctPoses(update);
  }

  std::vector<Vec3> camera_W;  ///< camera position of every integrated frame, in order
  int corrections = 0;

 private:
  std::unique_ptr<Agent> agent_;
  bool forward_;
};

struct FrameRun {
  RunRecord record;
  std::vector<Vec3> camera_W;
  int corrections = 0;
};

/// 120 simulated seconds in the 2 x 2 maze: loops round its walls, some closed by the estimator.
FrameRun run(PlannerFrame frame, bool forward = true) {
  const BuiltinWorld& maze = smallMaze();
  real::ExplorerOptions options = scenarioExplorerOptions(maze.scenario);
  options.v_max = 1.5;
  RecordingAgent agent(options, forward);
  const SimulationTask task = scenarioTask(maze.scenario, maze.world, options.v_max);
  SimulationOptions sim = plannerSimulationOptions(options);
  sim.max_time = 120.0;
  sim.seed = 2;
  sim.planner_frame = frame;
  FrameRun r;
  r.record = simulate(task, agent, sim);
  r.camera_W = agent.camera_W;
  r.corrections = agent.corrections;
  return r;
}

/// [m] largest distance between the camera position a frame was integrated at and the body
/// position of the reported estimate at that frame (the camera sits at the body origin).
double largestOffsetFromEstimate(const FrameRun& r) {
  REQUIRE(r.camera_W.size() == r.record.trajectory_est.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < r.camera_W.size(); ++k) {
    worst = std::max(worst, (r.camera_W[k] - r.record.trajectory_est[k].p_W).norm());
  }
  return worst;
}

}  // namespace

TEST_CASE("In the estimate frame the planner sees the corrected pose and replans at every loop closure", "[sim][simulation]") {
  const FrameRun r = run(PlannerFrame::Estimate);
  const RunRecord& rec = r.record;
  INFO("outcome " << toString(rec.outcome) << ", loop closures " << rec.loop_closures);
  REQUIRE(rec.loop_closures > 0);  // otherwise nothing below is exercised
  REQUIRE(r.corrections == rec.loop_closures);
  REQUIRE(rec.collisions == 0);
  // Frames are integrated at the reported estimate itself (1e-9: one compose/inverse of doubles).
  REQUIRE(largestOffsetFromEstimate(r) < 1e-9);
  // simulate() ran to its end, so after every closure the agent's new trajectory joined the
  // corrected setpoint (within 1 mm; the guard is tested below): the vehicle flew on from
  // where it was instead of jumping back onto the uncorrected plan. (A speed bound on the
  // true track cannot show this: the estimator's step noise, which the true vehicle absorbs
  // as it tracks setpoints in the drifting frame, reaches several cm per frame.)
}

TEST_CASE("In the odometry frame the planner never sees a loop correction", "[sim][simulation]") {
  const FrameRun r = run(PlannerFrame::Odometry);
  REQUIRE(r.record.loop_closures > 0);
  REQUIRE(r.corrections == 0);
  // The corrected estimate moved away from the odometry the planner flies in (the first
  // closure alone corrects centimetres or more).
  REQUIRE(largestOffsetFromEstimate(r) > 0.01);
}

TEST_CASE("An agent that ignores a loop correction is refused", "[sim][simulation]") {
  REQUIRE_THROWS_WITH(run(PlannerFrame::Estimate, false),
                      Catch::Contains("did not replan from the corrected state") && Catch::Contains("loop closure"));
}
