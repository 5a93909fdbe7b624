// The replay recording (real::sim::ReplayRecorder, SimulationOptions::replay): its frames rebuild
// what the agent held, and recording it changes nothing of the run.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>

#include "bits.hpp"
#include "scripted_agent.hpp"
#include "small_maze.hpp"

#include "real/explorer.hpp"
#include "real/map/detail/voxel_grid.hpp"
#include "real/sim/agent.hpp"
#include "real/sim/replay.hpp"
#include "real/sim/simulation.hpp"

using real::Aabb;
using real::Occupancy;
using real::Vec3;
using real::VoxelIndex;
using namespace real::sim;
using real::test::bits;
using real::test::smallMaze;

namespace {

/// What frames 0..k of a recording add up to.
struct Rebuilt {
  std::set<std::uint32_t> occupied;
  std::map<std::uint32_t, std::uint32_t> frontier;  // cell -> cluster number
  std::vector<Vec3> nodes;
  std::set<std::uint64_t> edges;
};

Rebuilt rebuild(const ReplayRecording& rec, std::size_t frames) {
  Rebuilt r;
  for (std::size_t k = 0; k < frames; ++k) {
    const ReplayFrame& f = rec.frames[k];
    for (auto v : f.occupied_removed) REQUIRE(r.occupied.erase(v) == 1);  // only what was there
    for (auto v : f.occupied_added) REQUIRE(r.occupied.insert(v).second);  // only what was not
    for (auto v : f.frontier_removed) REQUIRE(r.frontier.erase(v) == 1);
    for (const auto& [cell, cluster] : f.frontier_set) r.frontier[cell] = cluster;
    REQUIRE(f.nodes_kept <= r.nodes.size());
    r.nodes.resize(f.nodes_kept);
    r.nodes.insert(r.nodes.end(), f.nodes_new.begin(), f.nodes_new.end());
    for (auto e : f.edges_removed) REQUIRE(r.edges.erase(e) == 1);
    for (auto e : f.edges_added) REQUIRE(r.edges.insert(e).second);
  }
  return r;
}

std::set<std::uint32_t> occupiedOf(const real::MapView& map) {
  const real::detail::VoxelGrid grid(map);
  std::set<std::uint32_t> out;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (map.occupancy(grid.voxel(i)) == Occupancy::Occupied) out.insert(static_cast<std::uint32_t>(i));
  }
  return out;
}

real::ExplorerOptions mazeOptions() {
  real::ExplorerOptions o = scenarioExplorerOptions(smallMaze().scenario);
  o.v_max = 1.5;
  return o;
}

RunRecord mazeRun(Agent& agent, bool replay, double max_time = 40.0) {
  SimulationOptions sim = plannerSimulationOptions(mazeOptions());
  sim.max_time = max_time;
  sim.seed = 5;
  if (replay) sim.replay = ReplayOptions{};
  return simulate(scenarioTask(smallMaze().scenario, smallMaze().world, 1.5), agent, sim);
}

}  // namespace

TEST_CASE("Recording a replay changes nothing of the run", "[sim][replay]") {
  const auto plain_agent = makeExplorerAgent(mazeOptions());
  const auto replay_agent = makeExplorerAgent(mazeOptions());
  const RunRecord plain = mazeRun(*plain_agent, false);
  const RunRecord recorded = mazeRun(*replay_agent, true);
  REQUIRE_FALSE(plain.replay);
  REQUIRE(recorded.replay);
  REQUIRE(plain.trajectory_gt.size() == recorded.trajectory_gt.size());
  REQUIRE(plain.trajectory_gt.size() > 100);  // 40 s at 10 Hz: the loop really ran
  for (std::size_t k = 0; k < plain.trajectory_gt.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      REQUIRE(bits(plain.trajectory_gt[k].p_W[i]) == bits(recorded.trajectory_gt[k].p_W[i]));
      REQUIRE(bits(plain.trajectory_est[k].p_W[i]) == bits(recorded.trajectory_est[k].p_W[i]));
    }
  }
  REQUIRE(plain.events.size() == recorded.events.size());
  for (std::size_t k = 0; k < plain.events.size(); ++k) {
    REQUIRE(plain.events[k].kind == recorded.events[k].kind);
    REQUIRE(bits(plain.events[k].t) == bits(recorded.events[k].t));
  }
  REQUIRE(bits(plain.coverage) == bits(recorded.coverage));
  REQUIRE(bits(plain.sim_time_s) == bits(recorded.sim_time_s));
  REQUIRE(plain.loop_closures == recorded.loop_closures);
  REQUIRE(occupiedOf(plain_agent->map()) == occupiedOf(replay_agent->map()));
}

TEST_CASE("A run's replay frames add up to the agent's map, frontier and graph at the end", "[sim][replay]") {
  const auto agent = makeExplorerAgent(mazeOptions());
  const RunRecord run = mazeRun(*agent, true);
  const ReplayRecording& rec = *run.replay;
  const real::detail::VoxelGrid grid(agent->map());
  REQUIRE(rec.grid_lo == grid.lowest());
  REQUIRE(rec.grid_dims == grid.dims());
  REQUIRE(rec.resolution == agent->map().resolution());

  // One frame per simulated second from t = 0 (ReplayOptions.rate = 1 Hz), and the end.
  REQUIRE(rec.frames.front().t == 0.0);
  REQUIRE(rec.frames.back().t == run.sim_time_s);
  for (std::size_t k = 1; k + 1 < rec.frames.size(); ++k) {
    // A frame is taken at the first simulation step at or after its second.
    REQUIRE(rec.frames[k].t >= static_cast<double>(k) - 1e-9);
    REQUIRE(rec.frames[k].t < static_cast<double>(k) + 0.1);
  }
  REQUIRE(rec.frames.size() >= static_cast<std::size_t>(run.sim_time_s));

  const Rebuilt end = rebuild(rec, rec.frames.size());
  const std::set<std::uint32_t> occupied = occupiedOf(agent->map());
  REQUIRE(occupied.size() > 500);  // 40 s of flight saw walls
  REQUIRE(end.occupied == occupied);

  ReplayAgentState state;
  agent->replayState(state);
  REQUIRE(state.frontier.size() == end.frontier.size());
  std::map<std::uint64_t, std::uint32_t> numbers;  // the agent's cluster id -> the replay's number
  for (const auto& [cell, id] : state.frontier) {
    const auto it = end.frontier.find(static_cast<std::uint32_t>(grid.linear(cell)));
    REQUIRE(it != end.frontier.end());
    const auto [known, inserted] = numbers.emplace(id, it->second);
    REQUIRE(known->second == it->second);  // one cluster, one number
  }
  std::set<std::uint32_t> distinct;
  for (const auto& [id, number] : numbers) distinct.insert(number);
  REQUIRE(distinct.size() == numbers.size());  // and different clusters, different numbers

  std::vector<Vec3> nodes;
  std::vector<std::pair<int, int>> edges;
  agent->graph(nodes, edges);
  REQUIRE(nodes.size() > 5);
  REQUIRE(end.nodes == nodes);
  std::set<std::uint64_t> keys;
  for (const auto& [a, b] : edges) keys.insert(ReplayRecording::edgeKey(std::min(a, b), std::max(a, b)));
  REQUIRE(end.edges == keys);

  // The mode of each frame is the run's mode at that time (events.csv's "mode" rows).
  for (const ReplayFrame& f : rec.frames) {
    std::string mode = "startup";
    for (const RunEvent& e : run.events) {
      if (e.kind == "mode" && e.t <= f.t) mode = e.detail;
    }
    REQUIRE(f.mode == mode);
  }
  REQUIRE(run.camera_corners_B.size() == 4);
  for (const Vec3& c : run.camera_corners_B) {
    REQUIRE(c.x() > 0.0);                                      // the camera looks forward
    REQUIRE(c.norm() == Approx(mazeOptions().camera.max_range));  // out to r_max
  }
}

TEST_CASE("The recorder stores changes only, and samples the rest of the trajectory", "[sim][replay]") {
  const Aabb bounds{Vec3(0, 0, 0), Vec3(3, 3, 3)};
  test::ScriptedAgent agent(bounds, 0.3, [](const real::FlatState&, real::Trajectory&) { return test::flyOn(); });
  // The agent's map is written through on_frame; here it is reached by the same callback.
  real::GridMap* map = nullptr;
  agent.on_frame = [&map](real::GridMap& m, double) { map = &m; };
  agent.integrate(real::DepthImage{}, Eigen::Isometry3d::Identity(), 0.0);
  REQUIRE(map != nullptr);
  ReplayOptions options;
  options.rate = 2.0;
  options.max_plan_points = 11;
  ReplayRecorder recorder(agent.map(), options);
  const real::detail::VoxelGrid grid(agent.map());

  map->set(VoxelIndex(1, 1, 1), Occupancy::Occupied);
  map->set(VoxelIndex(2, 1, 1), Occupancy::Occupied);
  map->set(VoxelIndex(3, 1, 1), Occupancy::Free);
  recorder.record(0.0, "local", agent, {});
  REQUIRE(recorder.nextTime() == 0.5);
  map->set(VoxelIndex(1, 1, 1), Occupancy::Free);
  map->set(VoxelIndex(4, 4, 4), Occupancy::Occupied);
  recorder.record(0.52, "local", agent, {Vec3(1, 1, 1), Vec3(2, 2, 1)});
  REQUIRE(recorder.nextTime() == 1.0);

  const ReplayRecording& rec = recorder.recording();
  REQUIRE(rec.frames.size() == 2);
  const auto lin = [&](int x, int y, int z) { return static_cast<std::uint32_t>(grid.linear(VoxelIndex(x, y, z))); };
  std::vector<std::uint32_t> first{lin(1, 1, 1), lin(2, 1, 1)};
  std::sort(first.begin(), first.end());
  REQUIRE(rec.frames[0].occupied_added == first);
  REQUIRE(rec.frames[0].occupied_removed.empty());
  REQUIRE(rec.frames[1].occupied_added == std::vector<std::uint32_t>{lin(4, 4, 4)});
  REQUIRE(rec.frames[1].occupied_removed == std::vector<std::uint32_t>{lin(1, 1, 1)});
  REQUIRE(rec.frames[1].graph_path_W.size() == 2);
  REQUIRE(rec.frames[0].plan_W.empty());  // no trajectory yet

  // A 10 s flight: its rest from t is sampled with at most max_plan_points points.
  test::ScriptedAgent flier(bounds, 0.3, [](const real::FlatState&, real::Trajectory& trajectory) {
    trajectory = test::polynomialFlight(0.0, 10.0, Vec3(0.5, 0.5, 1), Vec3(0.2, 0.1, 0));
    return test::flyOn();
  });
  flier.plan(real::FlatState{});
  ReplayRecorder plan_recorder(flier.map(), options);
  plan_recorder.record(4.0, "local", flier, {});
  const std::vector<Vec3>& plan = plan_recorder.recording().frames[0].plan_W;
  REQUIRE(plan.size() == 11);
  REQUIRE((plan.front() - flier.trajectory().sample(4.0).p_W).norm() < 1e-12);
  REQUIRE((plan.back() - flier.trajectory().sample(10.0).p_W).norm() < 1e-12);
}

TEST_CASE("ReplayOptions name a bad field", "[sim][replay]") {
  ReplayOptions o;
  o.rate = 0.0;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("ReplayOptions.rate"));
  o = ReplayOptions{};
  o.max_plan_points = 1;
  REQUIRE_THROWS_WITH(o.validate(), "ReplayOptions.max_plan_points must be >= 2, got 1");
  SimulationOptions sim;
  sim.replay = ReplayOptions{};
  sim.replay->plan_spacing = -1.0;
  REQUIRE_THROWS_WITH(sim.validate(), Catch::Contains("ReplayOptions.plan_spacing"));
}
