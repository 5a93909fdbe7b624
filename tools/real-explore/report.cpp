#include "real-explore/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>

#include "real-explore/map_file.hpp"
#include "real-explore/output_folder.hpp"
#include "real-explore/pictures.hpp"
#include "real-explore/replay_page.hpp"
#include "real/core/error.hpp"
#include "real/sim/metrics.hpp"

namespace real::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::ofstream openForWriting(const fs::path& file) {
  std::ofstream out(file);
  if (!out) throw Error("cannot write '" + file.string() + "'");
  return out;
}

void finish(std::ofstream& out, const fs::path& file) {
  out.flush();
  if (!out) throw Error("writing '" + file.string() + "' failed");
}

std::ifstream openForReading(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read '" + file.string() + "'");
  return in;
}

std::string number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

double toDouble(const std::string& s, const fs::path& file, int line) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) {
    throw Error("'" + file.string() + "' line " + std::to_string(line) + ": bad number '" + s + "'");
  }
  return v;
}

std::optional<double> optionalNumber(const json& j, const std::string& key) {
  if (!j.contains(key)) throw Error("metrics.json lacks key '" + key + "'");
  const json& v = j.at(key);
  if (v.is_null()) return std::nullopt;
  if (!v.is_number()) throw Error("metrics.json key '" + key + "' must be a number or null");
  return v.get<double>();
}

double requiredNumber(const json& j, const std::string& key) {
  const auto v = optionalNumber(j, key);
  if (!v) throw Error("metrics.json key '" + key + "' must be a number, got null");
  return *v;
}

std::string requiredString(const json& j, const std::string& key) {
  if (!j.contains(key) || !j.at(key).is_string()) {
    throw Error("metrics.json key '" + key + "' must be a string");
  }
  return j.at(key).get<std::string>();
}

}  // namespace

int exitStatus(sim::RunRecord::Outcome outcome) {
  switch (outcome) {
    case sim::RunRecord::Outcome::Complete: return kExitComplete;
    case sim::RunRecord::Outcome::Collision: return kExitCollision;
    case sim::RunRecord::Outcome::Stuck:
    case sim::RunRecord::Outcome::Timeout: return kExitStuckOrTimeout;
    case sim::RunRecord::Outcome::Interrupted: return kExitInterrupted;
  }
  return kExitStuckOrTimeout;
}

std::optional<int> exitStatusOf(const std::string& status) {
  using Outcome = sim::RunRecord::Outcome;
  for (const Outcome o : {Outcome::Complete, Outcome::Stuck, Outcome::Collision, Outcome::Timeout}) {
    if (status == sim::toString(o)) return exitStatus(o);
  }
  return std::nullopt;
}

std::optional<double> percentile(std::vector<double> values, double p) {
  if (values.empty()) {
    detail::require(p >= 0.0 && p <= 100.0, "percentile p must lie in [0, 100], got " + detail::toString(p));
    return std::nullopt;
  }
  return sim::percentile(std::move(values), p);
}

const std::vector<std::string>& metricsKeys() {
  // toJson() is the one place that lists the keys and their order.
  static const std::vector<std::string> keys = [] {
    const nlohmann::ordered_json example = toJson(RunMetrics{});
    std::vector<std::string> k;
    for (const auto& item : example.items()) k.push_back(item.key());
    return k;
  }();
  return keys;
}

RunMetrics metricsOf(const sim::RunRecord& r) {
  RunMetrics m;
  static_cast<sim::RunSummary&>(m) = r;
  m.status = sim::toString(r.outcome);
  m.planning_ms.local_p50 = percentile(r.local_planning_ms, 50.0);
  m.planning_ms.local_p99 = percentile(r.local_planning_ms, 99.0);
  m.planning_ms.global_p50 = percentile(r.global_planning_ms, 50.0);
  m.planning_ms.global_p99 = percentile(r.global_planning_ms, 99.0);
  return m;
}

nlohmann::ordered_json toJson(const RunMetrics& m) {
  const auto orNull = [](const std::optional<double>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
  };
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["status"] = m.status;
  j["planner"] = m.planner;
  j["world"] = m.world;
  j["seed"] = m.seed;
  j["v_max"] = m.v_max;
  j["exploration_time_s"] = orNull(m.exploration_time_s);
  j["t90_s"] = orNull(m.t90_s);
  j["t95_s"] = orNull(m.t95_s);
  j["t99_s"] = orNull(m.t99_s);
  j["coverage"] = m.coverage;
  j["known_fraction"] = m.known_fraction;
  j["free_as_occupied"] = m.free_as_occupied;
  j["occupied_as_free"] = m.occupied_as_free;
  j["explorable_volume_m3"] = m.explorable_volume_m3;
  j["explored_volume_m3"] = m.explored_volume_m3;
  j["path_length_m"] = m.path_length_m;
  j["mean_speed_mps"] = m.mean_speed_mps;
  j["collisions"] = m.collisions;
  j["pose_rmse_m"] = orNull(m.pose_rmse_m);
  j["loop_closures"] = m.loop_closures;
  j["loop_closures_active"] = m.loop_closures_active;
  j["loop_closures_passive"] = m.loop_closures_passive;
  j["planning_ms"] = nlohmann::ordered_json{{"local_p50", orNull(m.planning_ms.local_p50)},
                      {"local_p99", orNull(m.planning_ms.local_p99)},
                      {"global_p50", orNull(m.planning_ms.global_p50)},
                      {"global_p99", orNull(m.planning_ms.global_p99)}};
  j["sim_time_s"] = m.sim_time_s;
  j["wall_time_s"] = m.wall_time_s;
  return j;
}

RunMetrics metricsFromJson(const json& j) {
  if (!j.is_object()) throw Error("metrics.json must hold a JSON object");
  const auto& keys = metricsKeys();
  for (const auto& item : j.items()) {
    if (std::find(keys.begin(), keys.end(), item.key()) == keys.end()) {
      throw Error("metrics.json has unexpected key '" + item.key() + "'");
    }
  }
  RunMetrics m;
  m.status = requiredString(j, "status");
  m.planner = requiredString(j, "planner");
  m.world = requiredString(j, "world");
  if (!j.contains("seed") || !j.at("seed").is_number_unsigned()) {
    throw Error("metrics.json key 'seed' must be an integer >= 0");
  }
  m.seed = j.at("seed").get<std::uint64_t>();
  m.v_max = requiredNumber(j, "v_max");
  m.exploration_time_s = optionalNumber(j, "exploration_time_s");
  m.t90_s = optionalNumber(j, "t90_s");
  m.t95_s = optionalNumber(j, "t95_s");
  m.t99_s = optionalNumber(j, "t99_s");
  m.coverage = requiredNumber(j, "coverage");
  m.known_fraction = requiredNumber(j, "known_fraction");
  m.free_as_occupied = requiredNumber(j, "free_as_occupied");
  m.occupied_as_free = requiredNumber(j, "occupied_as_free");
  m.explorable_volume_m3 = requiredNumber(j, "explorable_volume_m3");
  m.explored_volume_m3 = requiredNumber(j, "explored_volume_m3");
  m.path_length_m = requiredNumber(j, "path_length_m");
  m.mean_speed_mps = requiredNumber(j, "mean_speed_mps");
  m.collisions = static_cast<int>(requiredNumber(j, "collisions"));
  m.pose_rmse_m = optionalNumber(j, "pose_rmse_m");
  m.loop_closures = static_cast<int>(requiredNumber(j, "loop_closures"));
  m.loop_closures_active = static_cast<int>(requiredNumber(j, "loop_closures_active"));
  m.loop_closures_passive = static_cast<int>(requiredNumber(j, "loop_closures_passive"));
  if (!j.contains("planning_ms") || !j.at("planning_ms").is_object()) {
    throw Error("metrics.json key 'planning_ms' must be an object");
  }
  const json& pm = j.at("planning_ms");
  m.planning_ms.local_p50 = optionalNumber(pm, "local_p50");
  m.planning_ms.local_p99 = optionalNumber(pm, "local_p99");
  m.planning_ms.global_p50 = optionalNumber(pm, "global_p50");
  m.planning_ms.global_p99 = optionalNumber(pm, "global_p99");
  m.sim_time_s = requiredNumber(j, "sim_time_s");
  m.wall_time_s = requiredNumber(j, "wall_time_s");
  return m;
}

RunMetrics readMetrics(const fs::path& file) {
  std::ifstream in = openForReading(file);
  try {
    return metricsFromJson(json::parse(in));
  } catch (const json::exception& e) {
    throw Error("'" + file.string() + "' is not valid JSON: " + e.what());
  } catch (const Error& e) {
    throw Error("'" + file.string() + "': " + e.what());
  }
}

void writeTum(const fs::path& file, const std::vector<sim::TimedPose>& poses) {
  std::ofstream out = openForWriting(file);
  for (const sim::TimedPose& p : poses) {
    const double qz = std::sin(0.5 * p.yaw), qw = std::cos(0.5 * p.yaw);
    out << number(p.t, 6) << ' ' << number(p.p_W.x(), 6) << ' ' << number(p.p_W.y(), 6) << ' '
        << number(p.p_W.z(), 6) << " 0 0 " << number(qz, 9) << ' ' << number(qw, 9) << '\n';
  }
  finish(out, file);
}

std::vector<sim::TimedPose> readTum(const fs::path& file) {
  std::ifstream in = openForReading(file);
  std::vector<sim::TimedPose> poses;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(ls >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) {
      throw Error("'" + file.string() + "' line " + std::to_string(n) + " is not 't x y z qx qy qz qw'");
    }
    const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    poses.push_back(sim::TimedPose{t, Vec3(x, y, z), yaw});
  }
  return poses;
}

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string q = "\"";
  for (char c : text) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

void writeEvents(const fs::path& file, const std::vector<sim::RunEvent>& events) {
  std::ofstream out = openForWriting(file);
  out << "t,kind,detail,x,y,z\n";
  for (const sim::RunEvent& e : events) {
    out << number(e.t, 3) << ',' << csvField(e.kind) << ',' << csvField(e.detail) << ','
        << number(e.p_W.x(), 3) << ',' << number(e.p_W.y(), 3) << ',' << number(e.p_W.z(), 3) << '\n';
  }
  finish(out, file);
}

void writeTimeline(const fs::path& file, const std::vector<sim::TimelineSample>& samples) {
  std::ofstream out = openForWriting(file);
  out << "t,coverage,ape_m,known\n";
  for (const sim::TimelineSample& s : samples) {
    out << number(s.t, 6) << ',' << number(s.coverage, 6) << ',' << number(s.ape_m, 6) << ','
        << number(s.known, 6) << '\n';
  }
  finish(out, file);
}

std::vector<sim::TimelineSample> readTimeline(const fs::path& file) {
  std::ifstream in = openForReading(file);
  std::vector<sim::TimelineSample> samples;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1 || line.empty()) continue;  // header
    const auto f = splitCsvLine(line);
    if (f.size() != 4) {
      throw Error("'" + file.string() + "' line " + std::to_string(n) + " must be t,coverage,ape_m,known");
    }
    samples.push_back(sim::TimelineSample{toDouble(f[0], file, n), toDouble(f[1], file, n),
                                          toDouble(f[2], file, n), toDouble(f[3], file, n)});
  }
  return samples;
}

void writeRunOutputs(const sim::RunRecord& record, const fs::path& dir, const std::string& command) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create output folder '" + dir.string() + "': " + ec.message());
  // metrics.json says "this folder holds a run": an earlier one's goes first, the new one
  // comes last, and every file is renamed into place only once written.
  fs::remove(dir / "metrics.json", ec);
  if (ec) throw Error("cannot replace '" + (dir / "metrics.json").string() + "': " + ec.message());
  writeTextAtomically(dir / "command.txt", command + "\n");
  const auto write = [&dir](const char* name, const std::function<void(const fs::path&)>& to) {
    writeAtomically(dir / name, to);
  };
  write("trajectory_gt.tum", [&](const fs::path& f) { writeTum(f, record.trajectory_gt); });
  write("trajectory_est.tum", [&](const fs::path& f) { writeTum(f, record.trajectory_est); });
  write("events.csv", [&](const fs::path& f) { writeEvents(f, record.events); });
  write("timeline.csv", [&](const fs::path& f) { writeTimeline(f, record.timeline); });
  write("coverage.png", [&](const fs::path& f) { writePng(drawCoverage(record), f); });
  if (record.map) {
    write("topdown.png", [&](const fs::path& f) { writePng(drawTopdown(*record.map, record), f); });
    write("map.bt", [&](const fs::path& f) { writeOctomap(*record.map, f); });
  }
  if (record.replay) write("replay.html", [&](const fs::path& f) { writeReplay(record, f); });
  write("metrics.json", [&](const fs::path& f) {
    std::ofstream out = openForWriting(f);
    out << toJson(metricsOf(record)).dump(2) << '\n';
    finish(out, f);
  });
}

}  // namespace real::tool
