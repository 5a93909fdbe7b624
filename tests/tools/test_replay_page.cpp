// replay.html's writer (tools/real-explore/replay_page.cpp): its byte encoding read back by a
// reader written here from the description in docs/usage.md, and the page's self-containment.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <random>

#include "real-explore/bench.hpp"
#include "real-explore/replay_page.hpp"
#include "real-explore/report.hpp"
#include "tool_test_util.hpp"

using namespace real;
using namespace real::tool;

namespace {

std::vector<std::uint8_t> fromBase64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    const auto v = alphabet.find(c);
    REQUIRE(v != std::string::npos);
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  return out;
}

/// The page script's reader, in C++.
struct Reader {
  std::vector<std::uint8_t> b;
  std::size_t i = 0;
  std::uint64_t varint() {
    std::uint64_t r = 0;
    int shift = 0;
    std::uint8_t c = 0;
    do {
      REQUIRE(i < b.size());
      c = b[i++];
      r |= static_cast<std::uint64_t>(c & 0x7f) << shift;
      shift += 7;
    } while (c & 0x80);
    return r;
  }
  std::int64_t signedVarint() {
    const std::uint64_t u = varint();
    return (u & 1) ? -static_cast<std::int64_t>((u + 1) / 2) : static_cast<std::int64_t>(u / 2);
  }
  std::vector<std::uint64_t> set() {
    std::vector<std::uint64_t> out(varint());
    std::uint64_t v = 0;
    for (auto& x : out) x = v += varint();
    return out;
  }
  std::vector<Vec3> points() {
    std::vector<Vec3> out(varint());
    Eigen::Matrix<std::int64_t, 3, 1> q = Eigen::Matrix<std::int64_t, 3, 1>::Zero();
    for (Vec3& p : out) {
      for (int a = 0; a < 3; ++a) q[a] += signedVarint();
      p = q.cast<double>() * kReplayQuantum;
    }
    return out;
  }
};

/// A run with a hand-made replay of two frames.
sim::RunRecord recordedRun() {
  sim::RunRecord r;
  r.planner = "real";
  r.world = "w</script><b>";  // a name that must not end the data's script element
  r.seed = 3;
  r.v_max = 1.5;
  r.bounds = Aabb{Vec3(0, 0, 0), Vec3(6, 6, 3)};
  r.sim_time_s = 1.3;
  for (int k = 0; k <= 13; ++k) {
    const double t = 0.1 * k;
    r.trajectory_gt.push_back(sim::TimedPose{t, Vec3(1 + 0.15 * k, 2, 1), -3.1 + 0.5 * k});
    r.trajectory_est.push_back(sim::TimedPose{t, Vec3(1 + 0.15 * k, 2.02, 1), 0.0});
  }
  r.timeline = {{0.0, 0.0, 0.0, 0.0}, {1.0, 0.2, 0.05, 0.3}};
  r.camera_corners_B = {Vec3(4, 4, 3), Vec3(4, -4, 3), Vec3(4, -4, -3), Vec3(4, 4, -3)};
  sim::ReplayRecording rec;
  rec.resolution = 0.3;
  rec.grid_dims = VoxelIndex(20, 20, 10);
  sim::ReplayFrame a;
  a.t = 0.0;
  a.mode = "startup";
  a.occupied_added = {5, 6, 7, 400, 3999};
  a.frontier_set = {{10, 1}, {11, 1}, {300, 2}};
  a.nodes_new = {Vec3(1, 2, 1)};
  sim::ReplayFrame b;
  b.t = 1.0;
  b.mode = "local";
  b.occupied_added = {8};
  b.occupied_removed = {6};
  b.frontier_removed = {10};
  b.frontier_set = {{11, 3}, {12, 3}};
  b.nodes_kept = 1;
  b.nodes_new = {Vec3(2.004, 2, 1.006), Vec3(-1.5, 0.25, 1)};
  b.edges_added = {sim::ReplayRecording::edgeKey(0, 1), sim::ReplayRecording::edgeKey(1, 2)};
  b.plan_W = {Vec3(2, 2, 1), Vec3(2.5, 2.1, 1)};
  b.graph_path_W = {Vec3(2, 2, 1), Vec3(5, 5, 1)};
  rec.frames = {a, b};
  rec.loops = {sim::ReplayLoopLink{1.2, Vec3(2, 2, 1), Vec3(2.5, 2, 1)}};
  r.replay = rec;
  return r;
}

}  // namespace

TEST_CASE("base64 gives RFC 4648's test vectors", "[tools][replay]") {
  const auto b = [](const std::string& s) { return base64(std::vector<std::uint8_t>(s.begin(), s.end())); };
  CHECK(b("") == "");
  CHECK(b("f") == "Zg==");
  CHECK(b("fo") == "Zm8=");
  CHECK(b("foo") == "Zm9v");
  CHECK(b("foob") == "Zm9vYg==");
  CHECK(b("fooba") == "Zm9vYmE=");
  CHECK(b("foobar") == "Zm9vYmFy");
}

TEST_CASE("Replay bytes read back: varints, signed values, sets and points", "[tools][replay]") {
  std::mt19937_64 rng(11);
  ReplayBytes w;
  std::vector<std::uint64_t> u;
  std::vector<std::int64_t> s;
  for (int k = 0; k < 200; ++k) {
    u.push_back(rng() >> (rng() % 64));
    s.push_back(static_cast<std::int64_t>(rng() >> (1 + rng() % 63)) * ((k % 2) ? -1 : 1));
  }
  u.push_back(0);
  u.push_back(~0ULL);
  s.push_back(std::numeric_limits<std::int64_t>::min() + 1);
  s.push_back(std::numeric_limits<std::int64_t>::max());
  for (auto v : u) w.varint(v);
  for (auto v : s) w.signedVarint(v);
  const std::vector<std::uint32_t> set{0, 1, 2, 70000, 70001, 4000000000u};
  w.sortedSet(set);
  const std::vector<Vec3> pts{Vec3(0.004, -0.006, 100.0), Vec3(-327.68, 5, 0), Vec3(1e3, -1e3, 0.015)};
  w.points(pts);

  Reader r{w.bytes()};
  for (auto v : u) REQUIRE(r.varint() == v);
  for (auto v : s) REQUIRE(r.signedVarint() == v);
  const auto back = r.set();
  REQUIRE(back == std::vector<std::uint64_t>(set.begin(), set.end()));
  const auto p = r.points();
  REQUIRE(p.size() == pts.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    // rounded to the 1 cm quantum: at most half of it off, plus double rounding
    REQUIRE((p[k] - pts[k]).cwiseAbs().maxCoeff() <= 0.5 * kReplayQuantum + 1e-9);
  }
  REQUIRE(r.i == w.bytes().size());
}

TEST_CASE("replayData holds every frame, path and loop of the run", "[tools][replay]") {
  const sim::RunRecord run = recordedRun();
  const nlohmann::ordered_json d = replayData(run);
  REQUIRE(d["frame_t"].get<std::vector<double>>() == std::vector<double>{0.0, 1.0});
  REQUIRE(d["modes"][d["frame_mode"][1].get<int>()] == "local");
  REQUIRE(d["grid_dims"].get<std::vector<int>>() == std::vector<int>{20, 20, 10});
  REQUIRE(d["loops"].size() == 1);

  Reader r{fromBase64(d["frames"].get<std::string>())};
  for (const sim::ReplayFrame& f : run.replay->frames) {
    const auto same = [](const auto& got, const auto& want) {
      REQUIRE(got.size() == want.size());
      for (std::size_t k = 0; k < got.size(); ++k) REQUIRE(got[k] == want[k]);
    };
    same(r.set(), f.occupied_removed);
    same(r.set(), f.occupied_added);
    same(r.set(), f.frontier_removed);
    const auto cells = r.set();
    REQUIRE(cells.size() == f.frontier_set.size());
    for (std::size_t k = 0; k < cells.size(); ++k) REQUIRE(cells[k] == f.frontier_set[k].first);
    for (std::size_t k = 0; k < cells.size(); ++k) REQUIRE(r.varint() == f.frontier_set[k].second);
    REQUIRE(r.varint() == f.nodes_kept);
    const auto near = [](const std::vector<Vec3>& got, const std::vector<Vec3>& want) {
      REQUIRE(got.size() == want.size());
      for (std::size_t k = 0; k < got.size(); ++k) REQUIRE((got[k] - want[k]).norm() < kReplayQuantum);
    };
    near(r.points(), f.nodes_new);
    same(r.set(), f.edges_removed);
    same(r.set(), f.edges_added);
    near(r.points(), f.plan_W);
    near(r.points(), f.graph_path_W);
  }
  REQUIRE(r.i == r.b.size());  // nothing left over

  // The true path: times [ms] and yaw [mrad] as deltas, positions as points.
  Reader t{fromBase64(d["truth"]["t"].get<std::string>())}, yaw{fromBase64(d["truth"]["yaw"].get<std::string>())};
  Reader p{fromBase64(d["truth"]["p"].get<std::string>())};
  REQUIRE(t.varint() == run.trajectory_gt.size());
  REQUIRE(yaw.varint() == run.trajectory_gt.size());
  const auto positions = p.points();
  std::int64_t ms = 0, mrad = 0;
  for (std::size_t k = 0; k < run.trajectory_gt.size(); ++k) {
    ms += t.signedVarint();
    mrad += yaw.signedVarint();
    REQUIRE(std::abs(ms * 1e-3 - run.trajectory_gt[k].t) <= 5e-4);
    REQUIRE(std::abs(mrad * 1e-3 - run.trajectory_gt[k].yaw) <= 5e-4);
    REQUIRE((positions[k] - run.trajectory_gt[k].p_W).norm() < kReplayQuantum);
  }
}

TEST_CASE("replay.html is one file that loads nothing", "[tools][replay]") {
  const std::filesystem::path dir = test::freshDir("replay_page");
  const sim::RunRecord run = recordedRun();
  writeRunOutputs(run, dir, "real-explore run");
  std::ifstream in(dir / "replay.html");
  const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The policy that forbids every load, and three.js r111 itself inlined.
  REQUIRE(page.find("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none';") != std::string::npos);
  REQUIRE(page.find("REVISION=\"111\"") != std::string::npos);
  REQUIRE(page.find("OrbitControls") != std::string::npos);
  REQUIRE(page.find("/*@") == std::string::npos);  // every placeholder filled
  REQUIRE(page.find("<script src") == std::string::npos);
  REQUIRE(page.find("<link") == std::string::npos);
  // The data parse back as JSON, "</" written "<\/" so that the world's name cannot end it.
  const std::string open = "<script type=\"application/json\" id=\"replay-data\">";
  const auto a = page.find(open) + open.size();
  const auto b = page.find("</script>", a);
  const std::string data = page.substr(a, b - a);
  REQUIRE(data.find("</") == std::string::npos);
  REQUIRE(nlohmann::json::parse(data)["world"] == "w</script><b>");
}

TEST_CASE("Without libjs-three a replay is refused with a message naming the file", "[tools][replay]") {
  const std::string missing = (test::freshDir("no_three") / "none").string();
  ::setenv("REAL_THREE_JS_DIR", missing.c_str(), 1);
  REQUIRE_THROWS_WITH(checkReplayAssets(), Catch::Contains(missing + "/build/three.min.js") && Catch::Contains("libjs-three"));
  REQUIRE_THROWS_WITH(replayHtml(recordedRun()), Catch::Contains("--no-replay"));
  ::unsetenv("REAL_THREE_JS_DIR");
  REQUIRE_NOTHROW(checkReplayAssets());
}

TEST_CASE("bench's table.md links each run's replay", "[tools][replay][bench]") {
  std::vector<BenchRow> rows(3);
  for (int k = 0; k < 3; ++k) {
    rows[k].metrics.planner = "real";
    rows[k].metrics.world = "w";
    rows[k].metrics.v_max = 1.5;
    rows[k].metrics.seed = static_cast<std::uint64_t>(k + 1);
    rows[k].metrics.status = k == 1 ? "stuck" : "complete";
    rows[k].metrics.exploration_time_s = 100.0 + k;
    rows[k].has_metrics = true;
    rows[k].run_dir = "runs/real-v1.5-s" + std::to_string(k + 1);
  }
  rows[0].has_replay = rows[1].has_replay = true;  // seed 3 left none
  const std::string md = tableMarkdown(rows, {"real"}, {1.5}, 3);
  CHECK(md.find("- real, 1.5 m/s: [s1](runs/real-v1.5-s1/replay.html) · [s2 stuck](runs/real-v1.5-s2/replay.html)\n") !=
        std::string::npos);
  CHECK(md.find("s3](") == std::string::npos);
  for (BenchRow& r : rows) r.has_replay = false;
  CHECK(tableMarkdown(rows, {"real"}, {1.5}, 3).find("## Replays") == std::string::npos);
}

TEST_CASE("The replay flags --replay-rate and --no-replay reach the request and every bench run", "[tools][replay][cli]") {
  const auto parse = [](std::vector<std::string> args) {
    args.insert(args.begin(), "real-explore");
    return parseCommandLine(args);
  };
  const RunRequest plain = parse({"run"}).run;
  CHECK(plain.replay);
  CHECK(plain.replay_rate_hz == 1.0);
  const RunRequest fast = parse({"run", "--replay-rate", "2.5"}).run;
  CHECK(fast.replay);
  CHECK(fast.replay_rate_hz == 2.5);
  CHECK_FALSE(parse({"run", "--no-replay"}).run.replay);

  // toRunArguments (what bench hands each child) gives the same request back.
  for (const RunRequest& r : {fast, parse({"run", "--no-replay"}).run}) {
    std::vector<std::string> args = toRunArguments(r);
    args.insert(args.begin(), "real-explore");
    const RunRequest q = parseCommandLine(args).run;
    CHECK(q.replay == r.replay);
    CHECK(q.replay_rate_hz == r.replay_rate_hz);
  }
  const BenchRequest bench = parse({"bench", "--no-replay", "--vmax", "1.5"}).bench;  // speeds: jobs to check
  CHECK_FALSE(bench.base.replay);
  REQUIRE_FALSE(benchJobs(bench).empty());
  for (const BenchJob& job : benchJobs(bench)) CHECK_FALSE(job.request.replay);

  CHECK_THROWS_WITH(parse({"run", "--replay-rate", "0"}), "--replay-rate must be a number > 0, got '0'");
  CHECK_THROWS_WITH(parse({"run", "--replay-rate", "fast"}), "--replay-rate must be a number > 0, got 'fast'");
  CHECK_THROWS_WITH(parse({"run", "--replay-rate", "500"}), "--replay-rate must be a rate in (0, 100] Hz, got '500'");
  CHECK_THROWS_WITH(parse({"run", "--replay-rate", "2", "--no-replay"}),
                    "--replay-rate '2' and --no-replay contradict each other");
}
