#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <octomap/OcTree.h>

#include "real-explore/map_file.hpp"
#include "real-explore/report.hpp"
#include "real/core/error.hpp"
#include "real/map/grid_map.hpp"
#include "synthetic_run.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;
using Catch::Matchers::Contains;

namespace {

std::vector<std::string> lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

sim::RunRecord recordWithoutOptionals() {
  sim::RunRecord r;
  r.planner = "real";
  r.world = "w";
  r.seed = 3;
  r.v_max = 1.5;
  r.outcome = sim::RunRecord::Outcome::Stuck;
  r.coverage = 0.5;
  return r;
}

}  // namespace

TEST_CASE("metrics.json has exactly the keys of issue 9 and null where not applicable", "[tool][report]") {
  // The list as issue 9 states it (plus the map's error classes), typed independently of
  // metricsKeys().
  const std::set<std::string> expected{"status", "planner", "world", "seed", "v_max", "exploration_time_s",
                                       "t90_s", "t95_s", "t99_s", "coverage", "known_fraction",
                                       "free_as_occupied", "occupied_as_free", "explorable_volume_m3",
                                       "explored_volume_m3", "path_length_m", "mean_speed_mps", "collisions",
                                       "pose_rmse_m", "loop_closures", "loop_closures_active",
                                       "loop_closures_passive", "planning_ms", "sim_time_s", "wall_time_s"};
  const auto dir = test::freshDir("report_keys");
  writeRunOutputs(recordWithoutOptionals(), dir, "real-explore run");
  std::ifstream in(dir / "metrics.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::set<std::string> keys;
  for (const auto& item : j.items()) keys.insert(item.key());
  CHECK(keys == expected);
  std::set<std::string> planning;
  for (const auto& item : j.at("planning_ms").items()) {
    planning.insert(item.key());
    CHECK(item.value().is_null());  // no planning call was recorded
  }
  CHECK(planning == std::set<std::string>{"local_p50", "local_p99", "global_p50", "global_p99"});
  for (const char* k : {"exploration_time_s", "t90_s", "t95_s", "t99_s", "pose_rmse_m"}) CHECK(j.at(k).is_null());
  CHECK(j.at("status") == "stuck");
  CHECK(j.at("seed").is_number_unsigned());
  CHECK(j.at("coverage") == 0.5);
}

TEST_CASE("metrics.json values come from the record and read back", "[tool][report]") {
  sim::RunRecord r = recordWithoutOptionals();
  r.outcome = sim::RunRecord::Outcome::Complete;
  r.exploration_time_s = 160.5;
  r.t90_s = 120.0;
  r.pose_rmse_m = 0.42;
  r.known_fraction = 0.75;
  r.free_as_occupied = 0.125;
  r.occupied_as_free = 0.0625;
  r.loop_closures = 7;
  r.loop_closures_active = 2;
  r.loop_closures_passive = 5;
  r.local_planning_ms = {4.0, 1.0, 3.0, 2.0};  // sorted 1 2 3 4: p50 = 2.5, p99 = 3 + 0.97 = 3.97
  r.global_planning_ms = {10.0};
  const RunMetrics m = metricsOf(r);
  CHECK(m.planning_ms.local_p50 == Approx(2.5));
  CHECK(m.planning_ms.local_p99 == Approx(3.97));
  CHECK(m.planning_ms.global_p50 == 10.0);
  CHECK(m.planning_ms.global_p99 == 10.0);
  const RunMetrics back = metricsFromJson(nlohmann::json::parse(toJson(m).dump()));
  CHECK(back.status == "complete");
  CHECK(back.exploration_time_s == 160.5);
  CHECK(back.t90_s == 120.0);
  CHECK_FALSE(back.t95_s);
  CHECK(back.pose_rmse_m == 0.42);
  CHECK(back.planning_ms.local_p99 == m.planning_ms.local_p99);
  CHECK(back.seed == 3);
  CHECK(back.known_fraction == 0.75);
  CHECK(back.free_as_occupied == 0.125);
  CHECK(back.occupied_as_free == 0.0625);
  CHECK(back.loop_closures == 7);
  CHECK(back.loop_closures_active == 2);
  CHECK(back.loop_closures_passive == 5);

  nlohmann::json j = nlohmann::json::parse(toJson(m).dump());
  j.erase("t95_s");
  REQUIRE_THROWS_WITH(metricsFromJson(j), Contains("t95_s"));
  j = nlohmann::json::parse(toJson(m).dump());
  j["speed"] = 1;
  REQUIRE_THROWS_WITH(metricsFromJson(j), Contains("'speed'"));
  j = nlohmann::json::parse(toJson(m).dump());
  j["coverage"] = "high";
  REQUIRE_THROWS_WITH(metricsFromJson(j), Contains("coverage"));
}

TEST_CASE("percentile agrees with a full sort and linear interpolation", "[tool][report]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-50.0, 50.0);
  for (int n : {1, 2, 3, 10, 101, 1000}) {
    std::vector<double> v(static_cast<std::size_t>(n));
    for (double& x : v) x = value(rng);
    if (n > 3) v[1] = v[2];  // ties
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    for (double p : {0.0, 1.0, 25.0, 50.0, 73.3, 99.0, 100.0}) {
      // Reference: rank h = (n-1) p / 100 on the sorted values, linear between neighbours.
      const double h = (n - 1) * p / 100.0;
      const std::size_t lo = static_cast<std::size_t>(std::floor(h));
      const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
      const double ref = sorted[lo] + (h - lo) * (sorted[hi] - sorted[lo]);
      // 1e-12 relative: one multiply-add apart from the reference's own rounding.
      CHECK(*percentile(v, p) == Approx(ref).epsilon(1e-12).margin(1e-12));
    }
    CHECK(*percentile(v, 0.0) == sorted.front());
    CHECK(*percentile(v, 100.0) == sorted.back());
  }
  CHECK(*percentile({5.0, 1.0, 3.0}, 50.0) == 3.0);
  CHECK_FALSE(percentile({}, 50.0));
  REQUIRE_THROWS_WITH(percentile({1.0}, 101.0), Contains("101"));
  REQUIRE_THROWS_WITH(percentile({1.0, NAN}, 50.0), Contains("nan"));
}

TEST_CASE("TUM lines parse back to the poses with a yaw-only quaternion", "[tool][report]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-100.0, 100.0), yaw(-3.14159, 3.14159);
  std::vector<sim::TimedPose> poses;
  for (int i = 0; i < 200; ++i) poses.push_back({0.1 * i, Vec3(pos(rng), pos(rng), pos(rng)), yaw(rng)});
  const auto dir = test::freshDir("report_tum");
  writeTum(dir / "t.tum", poses);
  const auto text = lines(dir / "t.tum");
  REQUIRE(text.size() == poses.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    std::istringstream ls(text[i]);
    std::vector<double> f;
    for (double x; ls >> x;) f.push_back(x);
    REQUIRE(f.size() == 8);  // t x y z qx qy qz qw
    CHECK(f[4] == 0.0);
    CHECK(f[5] == 0.0);
    // 9 decimals per component: unit norm to ~1e-9.
    CHECK(std::hypot(f[6], f[7]) == Approx(1.0).margin(1e-8));
  }
  const auto back = readTum(dir / "t.tum");
  REQUIRE(back.size() == poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    CHECK(back[i].t == Approx(poses[i].t).margin(1e-6));
    // 6 decimals written: rounding error <= 5e-7 m.
    CHECK((back[i].p_W - poses[i].p_W).cwiseAbs().maxCoeff() <= 5.1e-7);
    // Quaternion components rounded to 1e-9 move the heading by about 2e-9 rad.
    CHECK(std::abs(wrapAngle(back[i].yaw - poses[i].yaw)) < 1e-8);
  }
}

TEST_CASE("events.csv quotes free text and splits back", "[tool][report]") {
  const std::vector<sim::RunEvent> events{{1.5, "mode", "global, to cluster 3", Vec3(1, 2, 3)},
                                          {2.25, "trigger", "dead \"end\"", Vec3(-1, 0, 0.5)}};
  const auto dir = test::freshDir("report_events");
  writeEvents(dir / "events.csv", events);
  const auto text = lines(dir / "events.csv");
  REQUIRE(text.size() == 3);
  CHECK(text[0] == "t,kind,detail,x,y,z");
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto f = splitCsvLine(text[i + 1]);
    REQUIRE(f.size() == 6);
    CHECK(std::stod(f[0]) == events[i].t);
    CHECK(f[1] == events[i].kind);
    CHECK(f[2] == events[i].detail);
    CHECK(std::stod(f[3]) == events[i].p_W.x());
    CHECK(std::stod(f[5]) == events[i].p_W.z());
  }
}

TEST_CASE("timeline.csv round trip", "[tool][report]") {
  const std::vector<sim::TimelineSample> s{{0.0, 0.0, 0.0, 0.0}, {0.5, 0.125, 0.03125, 0.25}, {1.0, 0.96875, 1.5, 0.984375}};
  const auto dir = test::freshDir("report_timeline");
  writeTimeline(dir / "timeline.csv", s);
  const auto back = readTimeline(dir / "timeline.csv");
  REQUIRE(back.size() == s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    CHECK(back[i].t == s[i].t);  // dyadic values with 6 decimals are exact
    CHECK(back[i].coverage == s[i].coverage);
    CHECK(back[i].ape_m == s[i].ape_m);
    CHECK(back[i].known == s[i].known);
  }
}

TEST_CASE("Exit statuses map outcomes as documented", "[tool][report]") {
  CHECK(exitStatus(sim::RunRecord::Outcome::Complete) == 0);
  CHECK(exitStatus(sim::RunRecord::Outcome::Collision) == 3);
  CHECK(exitStatus(sim::RunRecord::Outcome::Stuck) == 4);
  CHECK(exitStatus(sim::RunRecord::Outcome::Timeout) == 4);
  CHECK(exitStatus(sim::RunRecord::Outcome::Interrupted) == 128);  // + the signal's number
  CHECK(kExitBadInput == 2);
  // What bench --resume and --collect give runs they did not start themselves.
  CHECK(exitStatusOf("complete") == 0);
  CHECK(exitStatusOf("collision") == 3);
  CHECK(exitStatusOf("stuck") == 4);
  CHECK(exitStatusOf("timeout") == 4);
  CHECK_FALSE(exitStatusOf("interrupted"));
  CHECK_FALSE(exitStatusOf("error"));
}

TEST_CASE("A run writes every output file", "[tool][report]") {
  RunRequest req;
  const sim::RunRecord r = test::syntheticRun(req, nullptr);
  const auto dir = test::freshDir("report_all");
  writeRunOutputs(r, dir / "run", "real-explore run --seed 1");
  for (const char* f : {"metrics.json", "trajectory_gt.tum", "trajectory_est.tum", "events.csv", "timeline.csv",
                        "coverage.png", "topdown.png", "map.bt", "command.txt"}) {
    INFO(f);
    CHECK(std::filesystem::file_size(dir / "run" / f) > 0);
  }
  // Only the final names: every file was renamed into place.
  for (const auto& entry : std::filesystem::directory_iterator(dir / "run")) {
    CHECK(entry.path().extension() != ".partial");
  }
  CHECK(lines(dir / "run" / "trajectory_gt.tum").size() == r.trajectory_gt.size());
}

TEST_CASE("map.bt holds the map's voxels at the same cells", "[tool][report]") {
  Aabb b;
  b.min = Vec3(-1.0, 0.0, 0.0);
  b.max = Vec3(2.0, 1.5, 0.9);
  GridMap map(b, 0.3);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> state(0, 2);
  const VoxelIndex lo = map.minVoxel(), hi = map.maxVoxel();
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) map.set(VoxelIndex(x, y, z), static_cast<Occupancy>(state(rng)));
  const auto dir = test::freshDir("report_bt");
  writeOctomap(map, dir / "map.bt");
  octomap::OcTree tree(0.1);
  REQUIRE(tree.readBinary((dir / "map.bt").string()));
  CHECK(tree.getResolution() == Approx(0.3));
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const Vec3 c = map.centerOf(VoxelIndex(x, y, z));
        const octomap::OcTreeNode* n = tree.search(c.x(), c.y(), c.z());
        const Occupancy expected = map.occupancy(VoxelIndex(x, y, z));
        const Occupancy got = !n ? Occupancy::Unknown : tree.isNodeOccupied(n) ? Occupancy::Occupied : Occupancy::Free;
        CHECK(static_cast<int>(got) == static_cast<int>(expected));
      }
}
