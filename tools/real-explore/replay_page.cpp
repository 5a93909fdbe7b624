#include "real-explore/replay_page.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "real-explore/pictures.hpp"
#include "real/core/error.hpp"

// The page's HTML template and script (replay_page.html, replay_page.js), embedded by CMake.
namespace real::tool::assets {
extern const char kReplayPageHtml[];
extern const char kReplayPageJs[];
}  // namespace real::tool::assets

namespace real::tool {
namespace {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

Eigen::Vector3i quantised(const Vec3& p) {
  return (p / kReplayQuantum).array().round().cast<int>().matrix();
}

/// A number rounded to `digits` decimals, as JSON writes it.
double rounded(double v, int digits) {
  const double s = std::pow(10.0, digits);
  return std::round(v * s) / s;
}

ojson triple(const Vec3& v) { return ojson::array({rounded(v.x(), 3), rounded(v.y(), 3), rounded(v.z(), 3)}); }

/// A path as times [ms] (deltas), positions and yaw [mrad] (deltas), each base64 bytes.
ojson pathData(const std::vector<sim::TimedPose>& poses) {
  ReplayBytes t, p, yaw;
  std::vector<Vec3> positions;
  std::int64_t last_ms = 0, last_yaw = 0;
  t.varint(poses.size());
  yaw.varint(poses.size());
  for (const sim::TimedPose& pose : poses) {
    const auto ms = static_cast<std::int64_t>(std::llround(pose.t * 1e3));
    const auto y = static_cast<std::int64_t>(std::llround(pose.yaw * 1e3));
    t.signedVarint(ms - last_ms);
    yaw.signedVarint(y - last_yaw);
    last_ms = ms;
    last_yaw = y;
    positions.push_back(pose.p_W);
  }
  p.points(positions);
  return ojson{{"n", poses.size()}, {"t", base64(t.bytes())}, {"p", base64(p.bytes())}, {"yaw", base64(yaw.bytes())}};
}

std::string readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw Error("cannot read three.js file '" + file.string() +
                "' for replay.html: install Debian's libjs-three, set REAL_THREE_JS_DIR, or run with --no-replay");
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A script inlined into a <script> element must not end it early.
std::string inlineScript(std::string text, const std::string& what) {
  if (text.find("</script") != std::string::npos || text.find("<!--") != std::string::npos) {
    throw Error(what + " holds '</script' or '<!--' and cannot be inlined into replay.html");
  }
  return text;
}

void replaceOnce(std::string& text, const std::string& marker, const std::string& with) {
  const auto at = text.find(marker);
  if (at == std::string::npos) throw Error("replay.html template lacks " + marker);
  text.replace(at, marker.size(), with);
}

}  // namespace

void ReplayBytes::varint(std::uint64_t v) {
  while (v >= 0x80) {
    bytes_.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  bytes_.push_back(static_cast<std::uint8_t>(v));
}

void ReplayBytes::signedVarint(std::int64_t v) {
  varint(v >= 0 ? static_cast<std::uint64_t>(v) << 1 : ((static_cast<std::uint64_t>(-(v + 1))) << 1) | 1);
}

void ReplayBytes::points(const std::vector<Vec3>& points_W) {
  varint(points_W.size());
  Eigen::Vector3i last = Eigen::Vector3i::Zero();
  for (const Vec3& p : points_W) {
    const Eigen::Vector3i q = quantised(p);
    for (int a = 0; a < 3; ++a) signedVarint(static_cast<std::int64_t>(q[a]) - last[a]);
    last = q;
  }
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t(bytes[i]) << 16) | (std::uint32_t(bytes[i + 1]) << 8) | bytes[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(v >> s) & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = std::uint32_t(bytes[i]) << 16;
    if (rest == 2) v |= std::uint32_t(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

ojson replayData(const sim::RunRecord& r) {
  detail::require(r.replay.has_value(), "replayData: the run was recorded without a replay");
  const sim::ReplayRecording& rec = *r.replay;
  ojson j = ojson::object();
  j["format"] = 1;
  j["planner"] = r.planner;
  j["world"] = r.world;
  j["seed"] = r.seed;
  j["v_max"] = r.v_max;
  j["status"] = sim::toString(r.outcome);
  j["exploration_time_s"] = r.exploration_time_s ? ojson(rounded(*r.exploration_time_s, 1)) : ojson(nullptr);
  j["coverage"] = rounded(r.coverage, 4);
  j["loop_closures"] = r.loop_closures;
  j["end_t"] = rounded(r.sim_time_s, 3);
  j["bounds"] = ojson::array({triple(r.bounds.min), triple(r.bounds.max)});
  const auto [band_lo, band_hi] = topdownBand(r.bounds);
  j["band"] = ojson::array({rounded(band_lo, 3), rounded(band_hi, 3)});
  j["resolution"] = rec.resolution;
  j["grid_lo"] = ojson::array({rec.grid_lo.x(), rec.grid_lo.y(), rec.grid_lo.z()});
  j["grid_dims"] = ojson::array({rec.grid_dims.x(), rec.grid_dims.y(), rec.grid_dims.z()});
  j["quantum"] = kReplayQuantum;
  ojson corners = ojson::array();
  for (const Vec3& c : r.camera_corners_B) corners.push_back(triple(c));
  j["camera_corners"] = corners;
  j["truth"] = pathData(r.trajectory_gt);
  j["estimate"] = pathData(r.trajectory_est);

  ojson tl_t = ojson::array(), tl_cov = ojson::array(), tl_ape = ojson::array();
  for (const sim::TimelineSample& s : r.timeline) {
    tl_t.push_back(rounded(s.t, 2));
    tl_cov.push_back(rounded(s.coverage, 4));
    tl_ape.push_back(rounded(s.ape_m, 3));
  }
  j["timeline"] = ojson{{"t", tl_t}, {"coverage", tl_cov}, {"ape_m", tl_ape}};

  ojson loops = ojson::array();
  for (const sim::ReplayLoopLink& l : rec.loops) {
    loops.push_back(ojson::array({rounded(l.t, 2), triple(l.current_W), triple(l.earlier_W)}));
  }
  j["loops"] = loops;

  // Frames: their times and modes as JSON, their contents as one byte stream.
  std::vector<std::string> modes;
  ojson frame_t = ojson::array(), frame_mode = ojson::array();
  ReplayBytes bytes;
  for (const sim::ReplayFrame& f : rec.frames) {
    frame_t.push_back(rounded(f.t, 3));
    auto it = std::find(modes.begin(), modes.end(), f.mode);
    if (it == modes.end()) it = modes.insert(modes.end(), f.mode);
    frame_mode.push_back(it - modes.begin());
    bytes.sortedSet(f.occupied_removed);
    bytes.sortedSet(f.occupied_added);
    bytes.sortedSet(f.frontier_removed);
    std::vector<std::uint32_t> cells, clusters;
    for (const auto& [cell, cluster] : f.frontier_set) {
      cells.push_back(cell);
      clusters.push_back(cluster);
    }
    bytes.sortedSet(cells);
    for (std::uint32_t c : clusters) bytes.varint(c);
    bytes.varint(f.nodes_kept);
    bytes.points(f.nodes_new);
    bytes.sortedSet(f.edges_removed);
    bytes.sortedSet(f.edges_added);
    bytes.points(f.plan_W);
    bytes.points(f.graph_path_W);
  }
  j["modes"] = modes;
  j["frame_t"] = frame_t;
  j["frame_mode"] = frame_mode;
  j["frames"] = base64(bytes.bytes());
  return j;
}

fs::path threeJsDir() {
  if (const char* env = std::getenv("REAL_THREE_JS_DIR"); env && *env) return env;
  return REAL_THREE_JS_DIR;
}

namespace {
fs::path threeFile() { return threeJsDir() / "build" / "three.min.js"; }
fs::path orbitFile() { return threeJsDir() / "examples" / "js" / "controls" / "OrbitControls.js"; }
}  // namespace

void checkReplayAssets() {
  readFile(threeFile());
  readFile(orbitFile());
}

std::string replayHtml(const sim::RunRecord& record) {
  std::string page = assets::kReplayPageHtml;
  // JSON inside <script type="application/json">: "</" is written "<\/" (the same string).
  std::string data = replayData(record).dump();
  for (std::size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 3)) data.insert(at + 1, "\\");
  replaceOnce(page, "/*@THREE@*/", inlineScript(readFile(threeFile()), threeFile().string()));
  replaceOnce(page, "/*@ORBIT@*/", inlineScript(readFile(orbitFile()), orbitFile().string()));
  replaceOnce(page, "/*@PAGE@*/", inlineScript(assets::kReplayPageJs, "replay_page.js"));
  replaceOnce(page, "/*@DATA@*/", data);
  return page;
}

void writeReplay(const sim::RunRecord& record, const fs::path& file) {
  const std::string page = replayHtml(record);
  std::ofstream out(file, std::ios::binary);
  if (!out) throw Error("cannot write '" + file.string() + "'");
  out << page;
  out.flush();
  if (!out) throw Error("writing '" + file.string() + "' failed");
}

}  // namespace real::tool
