#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "real-explore/bench.hpp"
#include "real-explore/process.hpp"
#include "real-explore/report.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(' '), b = s.find_last_not_of(' ');
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::string> tableCells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string c;
  std::getline(in, c, '|');  // before the first bar
  while (std::getline(in, c, '|')) cells.push_back(trim(c));
  return cells;
}

/// "12.3 ± 4.5" -> (12.3, 4.5)
std::pair<double, double> meanStdOf(const std::string& cell) {
  const auto pm = cell.find("±");
  REQUIRE(pm != std::string::npos);
  return {std::stod(cell.substr(0, pm)), std::stod(cell.substr(pm + std::string("±").size()))};
}

/// Mean and sample std by the sum-of-squares formula (a different route from meanStd()).
std::pair<double, double> reference(const std::vector<double>& v) {
  double s = 0.0, ss = 0.0;
  for (double x : v) {
    s += x;
    ss += x * x;
  }
  const double n = static_cast<double>(v.size()), mean = s / n;
  return {mean, v.size() > 1 ? std::sqrt(std::max(0.0, (ss - n * mean * mean) / (n - 1))) : 0.0};
}

/// Reads results.csv and checks every number of table.md against it; returns how many cells it checked.
int checkTableAgainstResults(const std::filesystem::path& dir, const std::vector<std::string>& planners,
                             const std::vector<std::string>& speeds) {
  std::ifstream csv(dir / "results.csv");
  std::string line;
  std::getline(csv, line);
  const auto header = splitCsvLine(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  struct Group {
    std::vector<double> t, rmse, known;
    int failed = 0, total = 0;
  };
  std::map<std::pair<std::string, std::string>, Group> groups;
  while (std::getline(csv, line)) {
    const auto f = splitCsvLine(line);
    REQUIRE(f.size() == header.size());
    Group& g = groups[{f[col["planner"]], f[col["v_max"]]}];
    ++g.total;
    if (f[col["status"]] != "complete" || f[col["exploration_time_s"]].empty()) {
      ++g.failed;
      continue;
    }
    g.t.push_back(std::stod(f[col["exploration_time_s"]]));
    if (!f[col["pose_rmse_m"]].empty()) g.rmse.push_back(std::stod(f[col["pose_rmse_m"]]));
    g.known.push_back(100.0 * std::stod(f[col["known_fraction"]]));
  }

  std::ifstream md(dir / "table.md");
  std::vector<std::vector<std::string>> first, second;
  bool in_second = false;
  while (std::getline(md, line)) {
    if (line.rfind("## Completed", 0) == 0) in_second = true;
    if (line.rfind("| ", 0) != 0 || line.find(" m/s |") == std::string::npos) continue;
    (in_second ? second : first).push_back(tableCells(line));
  }
  REQUIRE(first.size() == speeds.size());
  REQUIRE(second.size() == speeds.size() * planners.size());
  int checked = 0;
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    REQUIRE(first[i].size() == 2 + 2 * planners.size());
    CHECK(first[i][1] == speeds[i] + " m/s");
    for (std::size_t k = 0; k < planners.size(); ++k) {
      const Group& g = groups.at({planners[k], speeds[i]});
      const std::string& t_cell = first[i][2 + 2 * k];
      const std::string& rmse_cell = first[i][3 + 2 * k];
      INFO(planners[k] << " at " << speeds[i] << ": " << t_cell << " | " << rmse_cell);
      if (g.failed > 0) {
        CHECK(t_cell == "∞ (" + std::to_string(g.failed) + ")");
        CHECK(rmse_cell == "×");
      } else {
        const auto [tm, ts] = meanStdOf(t_cell);
        const auto [tm_ref, ts_ref] = reference(g.t);
        // One decimal printed: rounding error <= 0.05 (+ slack for the reference's own rounding).
        CHECK(std::abs(tm - tm_ref) <= 0.0501);
        CHECK(std::abs(ts - ts_ref) <= 0.0501);
        const auto [rm, rs] = meanStdOf(rmse_cell);
        const auto [rm_ref, rs_ref] = reference(g.rmse);
        CHECK(std::abs(rm - rm_ref) <= 0.00501);  // two decimals printed
        CHECK(std::abs(rs - rs_ref) <= 0.00501);
      }
      // Second table: completed count and the completed runs' mean.
      const auto& row = second[i * planners.size() + k];
      CHECK(row[2] == planners[k]);
      CHECK(row[3] == std::to_string(g.t.size()) + "/" + std::to_string(g.total));
      if (!g.t.empty()) CHECK(std::abs(meanStdOf(row[4]).first - reference(g.t).first) <= 0.0501);
      if (!g.known.empty()) {
        REQUIRE(row.size() == 10);
        CHECK(row[7] != "–");
        CHECK(std::abs(meanStdOf(row[7]).first - reference(g.known).first) <= 0.0501);  // known [%], one decimal
      }
      ++checked;
    }
  }
  return checked;
}

BenchRow row(const std::string& planner, double v, std::uint64_t seed, const std::string& status,
             std::optional<double> t, std::optional<double> rmse) {
  BenchRow r;
  r.has_metrics = status != "error";
  r.metrics.status = status;
  r.metrics.planner = planner;
  r.metrics.world = "maze";
  r.metrics.seed = seed;
  r.metrics.v_max = v;
  r.metrics.exploration_time_s = t;
  r.metrics.pose_rmse_m = rmse;
  r.metrics.coverage = 0.9;
  r.metrics.known_fraction = 0.9 + 0.01 * static_cast<double>(seed % 5);  // differs between runs
  r.exit_status = status == "complete" ? 0 : status == "error" ? 2 : 4;
  r.run_dir = "runs/" + planner + "-v" + formatNumber(v) + "-s" + std::to_string(seed);
  return r;
}

}  // namespace

TEST_CASE("table.md agrees with results.csv, failed runs included", "[tool][bench]") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> t(100.0, 300.0), e(0.1, 3.0);
  std::vector<BenchRow> rows;
  const std::vector<std::string> planners{"real", "nbvp", "real-nolc"};
  const std::vector<double> speeds{0.75, 1.5};
  for (const auto& p : planners)
    for (double v : speeds)
      for (std::uint64_t s = 1; s <= 5; ++s) {
        if (p == "nbvp" && v == 1.5 && s == 2) {
          rows.push_back(row(p, v, s, "stuck", std::nullopt, e(rng)));
        } else if (p == "nbvp" && v == 1.5 && s == 4) {
          rows.push_back(row(p, v, s, "error", std::nullopt, std::nullopt));  // no metrics.json
        } else if (p == "real-nolc" && v == 0.75 && s == 5) {
          rows.push_back(row(p, v, s, "collision", std::nullopt, e(rng)));
        } else {
          rows.push_back(row(p, v, s, "complete", t(rng), e(rng)));
        }
      }
  const auto dir = test::freshDir("bench_table");
  writeResultsCsv(dir / "results.csv", rows);
  std::ofstream(dir / "table.md") << tableMarkdown(rows, planners, speeds, 5);
  CHECK(checkTableAgainstResults(dir, planners, {"0.75", "1.5"}) == 6);
}

TEST_CASE("results.csv has one row per run with planning_ms flattened", "[tool][bench]") {
  std::vector<BenchRow> rows{row("real", 1.5, 1, "complete", 150.0, 0.5), row("real", 1.5, 2, "error", {}, {})};
  rows[0].metrics.planning_ms.local_p99 = 12.5;
  const auto dir = test::freshDir("bench_csv");
  writeResultsCsv(dir / "results.csv", rows);
  std::ifstream in(dir / "results.csv");
  std::string header, a, b;
  std::getline(in, header);
  std::getline(in, a);
  std::getline(in, b);
  const auto h = splitCsvLine(header), fa = splitCsvLine(a), fb = splitCsvLine(b);
  CHECK(h.size() == metricsKeys().size() - 1 + 4 + 2);  // planning_ms -> 4 columns, + exit_status, run_dir
  REQUIRE(fa.size() == h.size());
  REQUIRE(fb.size() == h.size());
  const auto at = [&](const std::vector<std::string>& f, const std::string& name) {
    return f[static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin())];
  };
  CHECK(at(fa, "planning_ms_local_p99") == "12.5");
  CHECK(at(fa, "planning_ms_global_p50").empty());  // null
  CHECK(at(fa, "exploration_time_s") == "150");
  CHECK(at(fb, "status") == "error");
  CHECK(at(fb, "coverage").empty());
  CHECK(at(fb, "exit_status") == "2");
  CHECK(at(fb, "run_dir") == "runs/real-v1.5-s2");
}

TEST_CASE("The median run is the middle one by exploration time, failures last", "[tool][bench]") {
  const std::vector<BenchRow> rows{row("real", 1, 1, "complete", 300.0, 1), row("real", 1, 2, "complete", 100.0, 1),
                                   row("real", 1, 3, "stuck", {}, 1),         row("real", 1, 4, "complete", 200.0, 1),
                                   row("nbvp", 1, 1, "stuck", {}, 1),         row("nbvp", 1, 2, "collision", {}, 1),
                                   row("real", 2, 1, "complete", 50.0, 1)};
  CHECK(medianRun(rows, "real", 1.0)->metrics.seed == 4);  // 100, 200, 300, inf -> index 1
  CHECK(medianRun(rows, "nbvp", 1.0)->metrics.seed == 1);  // all failed: ties broken by seed
  CHECK(medianRun(rows, "real", 2.0)->metrics.seed == 1);
  CHECK_FALSE(medianRun(rows, "nbvp", 2.0));
  CHECK(meanStd({2.0, 4.0, 9.0}).mean == Approx(5.0));
  CHECK(meanStd({2.0, 4.0, 9.0}).std == Approx(std::sqrt((9.0 + 1.0 + 16.0) / 2.0)));
  CHECK(meanStd({7.0}).std == 0.0);
}

TEST_CASE("Bench jobs cover planners x speeds x seeds with their own folders", "[tool][bench]") {
  BenchRequest b;
  b.planners = {"real", "nbvp"};
  b.v_max_list = {0.75, 2.5};
  b.runs = 3;
  b.out_dir = "sweep";
  const auto jobs = benchJobs(b);
  REQUIRE(jobs.size() == 12);
  CHECK(jobs.front().run_dir == "runs/real-v0.75-s1");
  CHECK(jobs.back().run_dir == "runs/nbvp-v2.5-s3");
  CHECK(jobs.back().request.out_dir == "sweep/runs/nbvp-v2.5-s3");
  CHECK(jobs.back().request.quiet);
  std::set<std::string> dirs;
  for (const auto& j : jobs) dirs.insert(j.run_dir);
  CHECK(dirs.size() == jobs.size());
}

TEST_CASE("bench runs child processes and its table agrees with its results", "[tool][bench]") {
  const auto dir = test::freshDir("bench_e2e");
  const std::vector<std::string> args{"bench", "--planners", "real,nbvp", "--vmax", "1,2", "--runs", "3",
                                      "--jobs", "2", "--max-time", "500", "--out", (dir / "sweep").string()};
  const auto status = runChildren(REAL_EXPLORE_SYNTHETIC, {ChildSpec{args, dir / "bench.log"}}, 1, nullptr).status;
  INFO(std::ifstream(dir / "bench.log").rdbuf());
  REQUIRE(status[0] == 0);
  for (const char* f : {"results.csv", "table.md", "ape.png"}) CHECK(std::filesystem::exists(dir / "sweep" / f));
  for (const char* run : {"real-v1-s1", "nbvp-v2-s3"}) {
    for (const char* f : {"metrics.json", "log.txt", "timeline.csv", "topdown.png"}) {
      CHECK(std::filesystem::exists(dir / "sweep" / "runs" / run / f));
    }
  }
  // The synthetic loop makes nbvp seed 2 stuck (exit 4): it shows as a failure.
  CHECK(readMetrics(dir / "sweep" / "runs" / "nbvp-v1-s2" / "metrics.json").status == "stuck");
  CHECK(checkTableAgainstResults(dir / "sweep", {"real", "nbvp"}, {"1", "2"}) == 4);
  std::ifstream md(dir / "sweep" / "table.md");
  std::stringstream text;
  text << md.rdbuf();
  CHECK(text.str().find("∞ (1)") != std::string::npos);
}

#ifdef REAL_EXPLORE_EXE
// The same check on the real simulation loop: every planner, including the two baselines, on
// two seeds of a 2 x 2-cell cut of the built-in maze.
TEST_CASE("real-explore bench with the baselines writes a table that agrees with its results", "[tool][bench][sim]") {
  const auto dir = test::freshDir("bench_real_loop");
  const std::vector<std::string> planners{"real", "nearest-frontier", "nbvp"};
  const std::vector<std::string> args{"bench", "--world", "builtin:maze", "--bounds", "0,0,0,8,8,3",
                                      "--planners", "real,nearest-frontier,nbvp", "--vmax", "1.5", "--runs", "2",
                                      "--jobs", "2", "--max-time", "300", "--out", (dir / "sweep").string()};
  const auto status = runChildren(REAL_EXPLORE_EXE, {ChildSpec{args, dir / "bench.log"}}, 1, nullptr).status;
  INFO(std::ifstream(dir / "bench.log").rdbuf());
  REQUIRE(status[0] == 0);
  for (const char* f : {"results.csv", "table.md", "ape.png"}) CHECK(std::filesystem::exists(dir / "sweep" / f));
  for (const auto& p : planners) {
    for (const char* seed : {"1", "2"}) {
      const auto run = dir / "sweep" / "runs" / (p + "-v1.5-s" + seed);
      REQUIRE(std::filesystem::exists(run / "metrics.json"));
      CHECK(std::filesystem::exists(run / "replay.html"));
      const RunMetrics m = readMetrics(run / "metrics.json");
      CHECK(m.planner == p);
      CHECK(m.collisions == 0);
      CHECK(std::filesystem::exists(run / "topdown.png"));
    }
  }
  CHECK(checkTableAgainstResults(dir / "sweep", planners, {"1.5"}) == 3);
}
#endif

TEST_CASE("runChildren limits parallelism and reports exit statuses", "[tool][bench]") {
  const auto dir = test::freshDir("bench_children");
  std::vector<ChildSpec> specs;
  for (int i = 0; i < 5; ++i) {
    // /bin/sh: exit with i and a line of output; the log captures it.
    specs.push_back({{"-c", "echo child " + std::to_string(i) + "; exit " + std::to_string(i)},
                     dir / ("c" + std::to_string(i) + ".log")});
  }
  std::vector<std::size_t> order;
  const auto status = runChildren("/bin/sh", specs, 2, [&](std::size_t i, int) { order.push_back(i); }).status;
  for (int i = 0; i < 5; ++i) {
    CHECK(status[static_cast<std::size_t>(i)] == i);
    std::ifstream log(dir / ("c" + std::to_string(i) + ".log"));
    std::string line;
    std::getline(log, line);
    CHECK(line == "child " + std::to_string(i));
  }
  CHECK(order.size() == 5);
  const auto missing = runChildren("/nonexistent/exe", {ChildSpec{{}, dir / "m.log"}}, 1, nullptr).status;
  CHECK(missing[0] == 127);
}
