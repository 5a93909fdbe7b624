// replay.html in a real browser: headless Chromium (Debian's chromium, installed by
// scripts/install-deps) opens the page of a short run from file://, with WebGL drawn by its
// software renderer (SwiftShader). The checks are on the screenshot's pixels and on Chromium's
// own log of every network request it made.
#include <catch2/catch.hpp>

#include <cmath>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <stb/stb_image.h>

#include "real-explore/process.hpp"
#include "tool_test_util.hpp"

#ifdef REAL_EXPLORE_EXE

using namespace real;
using namespace real::tool;
namespace fs = std::filesystem;

namespace {

std::string chromium() {
  if (const char* env = std::getenv("REAL_CHROMIUM"); env && *env) return env;
  return "/usr/bin/chromium";
}

std::string fileText(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The flags that work on a headless machine without a GPU or a network, and a fresh profile.
std::vector<std::string> browserArgs(const fs::path& profile) {
  return {"--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic",
          "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
          "--hide-scrollbars", "--enable-logging=stderr", "--v=0", "--user-data-dir=" + profile.string()};
}

/// Runs Chromium with `extra` arguments and `url`; returns its log (stdout and stderr).
std::string browse(const fs::path& dir, const std::string& name, std::vector<std::string> extra, const std::string& url) {
  std::vector<std::string> args = browserArgs(dir / ("profile-" + name));
  args.insert(args.end(), extra.begin(), extra.end());
  args.push_back(url);
  const fs::path log = dir / (name + ".log");
  const auto status = runChildren(chromium(), {ChildSpec{args, log}}, 1, nullptr).status;
  const std::string text = fileText(log);
  INFO(text);
  REQUIRE(status[0] == 0);
  return text;
}

struct Pixels {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  /// Pixels within `tol` of colour (r, g, b) on every channel.
  long count(int r, int g, int b, int tol) const {
    long n = 0;
    for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
      if (std::abs(rgb[i] - r) <= tol && std::abs(rgb[i + 1] - g) <= tol && std::abs(rgb[i + 2] - b) <= tol) ++n;
    }
    return n;
  }
  long notBackground() const { return static_cast<long>(rgb.size() / 3) - count(0xf2, 0xf2, 0xf2, 6); }
};

/// A screenshot of the page at `query` (1000 x 700 px, the panels hidden).
Pixels screenshot(const fs::path& dir, const fs::path& page, const std::string& name, const std::string& query) {
  const fs::path png = dir / (name + ".png");
  browse(dir, name, {"--window-size=1000,700", "--virtual-time-budget=5000", "--screenshot=" + png.string()},
         "file://" + page.string() + "?" + query);
  Pixels p;
  int n = 0;
  unsigned char* data = stbi_load(png.c_str(), &p.w, &p.h, &n, 3);
  REQUIRE(data != nullptr);
  p.rgb.assign(data, data + static_cast<std::size_t>(p.w) * p.h * 3);
  stbi_image_free(data);
  REQUIRE(p.w == 1000);
  REQUIRE(p.h == 700);
  return p;
}

/// The requests a page made, from Chromium's net log: those whose initiator is the page's
/// (file://) origin, which Chromium writes as "null"; its own background requests have none.
std::vector<std::string> pageRequests(const fs::path& net_log) {
  const nlohmann::json log = nlohmann::json::parse(fileText(net_log));
  const int start_job = log.at("constants").at("logEventTypes").at("URL_REQUEST_START_JOB").get<int>();
  std::vector<std::string> urls;
  for (const auto& e : log.at("events")) {
    if (e.at("type").get<int>() != start_job || !e.contains("params")) continue;
    const auto& p = e.at("params");
    const std::string initiator = p.value("initiator", "");
    if (initiator == "null" || initiator.rfind("file:", 0) == 0) urls.push_back(p.value("url", ""));
  }
  return urls;
}

constexpr int kTruth[3] = {0x00, 0x47, 0xff};  // the true path's colour in replay_page.js

}  // namespace

TEST_CASE("replay.html draws the map and the path in headless Chromium and loads nothing", "[tool][replay][browser]") {
  INFO("no " + chromium() + "? scripts/install-deps installs Debian's chromium");
  REQUIRE(fs::exists(chromium()));
  const fs::path dir = fs::absolute(test::freshDir("replay_browser"));
  const std::vector<std::string> args{"run", "--world", "builtin:maze", "--bounds", "0,0,0,8,8,3", "--max-time", "60",
                                      "--quiet", "--out", (dir / "run").string()};
  const auto status = runChildren(REAL_EXPLORE_EXE, {ChildSpec{args, dir / "run.log"}}, 1, nullptr).status;
  INFO(fileText(dir / "run.log"));
  REQUIRE((status[0] == 0 || status[0] == 4));  // complete, or out of time: both write every file
  const fs::path page = dir / "run" / "replay.html";
  REQUIRE(fs::exists(page));

  // Moving the slider (t=...) changes what is drawn: at 2 s little of the map and path, at the
  // end much more; the path's pixels are its colour, which no voxel takes.
  const Pixels early = screenshot(dir, page, "early", "t=2&layers=voxels,floor,truth&chrome=0");
  const Pixels end = screenshot(dir, page, "end", "t=end&layers=voxels,floor,truth&chrome=0");
  const Pixels voxels_only = screenshot(dir, page, "voxels", "t=end&layers=voxels,floor&chrome=0");
  const long area = 1000L * 700L;
  const long path_end = end.count(kTruth[0], kTruth[1], kTruth[2], 40);
  const long path_early = early.count(kTruth[0], kTruth[1], kTruth[2], 40);
  INFO("non-background pixels: early " << early.notBackground() << ", end " << end.notBackground()
                                       << ", voxels only " << voxels_only.notBackground() << "; path pixels: early "
                                       << path_early << ", end " << path_end);
  CHECK(voxels_only.count(kTruth[0], kTruth[1], kTruth[2], 40) == 0);
  CHECK(path_end > 1000);                // ~60 s of path, 0.12 m wide at ~35 px/m
  CHECK(path_end > 3 * path_early + 100);
  CHECK(voxels_only.notBackground() > area / 20);  // walls and floor fill much of the view
  CHECK(end.notBackground() > 2 * early.notBackground());

  // The whole page, and what it says it drew; Chromium's net log of the same load.
  const fs::path net_log = dir / "page-net.json";
  const std::string dom = browse(dir, "page", {"--virtual-time-budget=5000", "--log-net-log=" + net_log.string(),
                                               "--dump-dom"},
                                 "file://" + page.string() + "?t=end&selftest=1");
  const auto a = dom.find("<pre id=\"replay-status\">"), b = dom.find("</pre>", a);
  REQUIRE(a != std::string::npos);
  const nlohmann::json drawn = nlohmann::json::parse(dom.substr(a + 24, b - a - 24));
  INFO(drawn.dump());
  CHECK(drawn.at("webgl_error") == 0);
  CHECK(drawn.at("voxels_drawn").get<int>() > 300);
  CHECK(drawn.at("nodes").get<int>() > 3);
  // 1 Hz over the simulated time, up to 60 s (the run may finish the small room sooner).
  const nlohmann::json metrics = nlohmann::json::parse(fileText(dir / "run" / "metrics.json"));
  const double simulated = metrics.at("sim_time_s").get<double>();
  CHECK(simulated > 20.0);
  CHECK(drawn.at("frames").get<int>() >= static_cast<int>(std::floor(simulated)));
  CHECK(dom.find("Uncaught") == std::string::npos);
  CHECK(dom.find("Content Security Policy") == std::string::npos);
  const auto requests = pageRequests(net_log);
  CHECK(requests.empty());

  // Play: from t = 0 for 3 s of the browser's (virtual) time, 8x runs further than 1x.
  const auto playedTo = [&](const std::string& speed) {
    const std::string out = browse(dir, "play" + speed, {"--virtual-time-budget=3000", "--dump-dom"},
                                   "file://" + page.string() + "?t=0&play=1&selftest=1&speed=" + speed);
    const auto at = out.find("<pre id=\"replay-status\">"), to = out.find("</pre>", at);
    REQUIRE(at != std::string::npos);
    const nlohmann::json s = nlohmann::json::parse(out.substr(at + 24, to - at - 24));
    CHECK(s.at("speed").get<int>() == std::stoi(speed));
    return s.at("t").get<double>();
  };
  const double at_1x = playedTo("1"), at_8x = playedTo("8");
  INFO("played to " << at_1x << " s at 1x, " << at_8x << " s at 8x");
  CHECK(at_1x > 0.5);
  CHECK(at_8x > 3.0 * at_1x);

  // The same net-log check sees a page's request: a page that fetches from loopback port 9
  // (nothing listens there) shows up.
  std::ofstream(dir / "fetches.html") << "<!doctype html><script>fetch('http://127.0.0.1:9/probe').catch(function(){});"
                                         "</script><img src=\"http://127.0.0.1:9/img.png\">";
  browse(dir, "fetches", {"--virtual-time-budget=2000", "--log-net-log=" + (dir / "fetches-net.json").string(),
                          "--dump-dom"},
         "file://" + (dir / "fetches.html").string());
  CHECK(pageRequests(dir / "fetches-net.json").size() >= 1);
}

#endif
