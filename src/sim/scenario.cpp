// scenario.yaml into a Scenario (yaml-cpp), and a scenario's world.
#include "real/sim/scenario.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "io/yaml_document.hpp"
#include "real/core/error.hpp"
#include "real/explorer/explorer_options.hpp"
#include "real/sim/builtin_worlds.hpp"
#include "real/sim/world_loader.hpp"

namespace real::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
const std::string kBuiltin = "builtin:";

/// Reads one YAML file; every error names the file and the dotted key.
class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error("scenario '" + file_ + "': key '" + key + "' " + what);
  }

  /// Rejects keys of `map` outside `allowed` (typos are errors, not silently ignored).
  void requireKeys(const YAML::Node& map, const std::string& key, const std::set<std::string>& allowed) const {
    if (!map.IsMap()) fail(key, "must be a mapping");
    for (const auto& entry : map) {
      const std::string& name = entry.first.Scalar();  // checkDocument: keys are scalars
      if (allowed.count(name) == 0) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(key.empty() ? name : key + "." + name, "is unknown (expected one of: " + list + ")");
      }
    }
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "must be a number");
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "must be a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(key, "must be a finite number, got '" + node.Scalar() + "'");
    return v;
  }

  /// An integer >= 1 (below 2^53, where doubles stop holding every integer).
  std::size_t count(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (!(v >= 1.0 && v < 9.007199254740992e15 && v == std::floor(v))) {
      fail(key, "must be an integer >= 1, got '" + node.Scalar() + "'");
    }
    return static_cast<std::size_t>(v);
  }

  std::vector<double> numbers(const YAML::Node& node, const std::string& key, std::size_t expected) const {
    std::vector<double> out;
    if (node.IsScalar() && expected == 0) return {number(node, key)};  // a single speed
    if (!node.IsSequence()) fail(key, "must be a list of numbers");
    for (std::size_t i = 0; i < node.size(); ++i) out.push_back(number(node[i], key + "[" + std::to_string(i) + "]"));
    if (expected != 0 && out.size() != expected) {
      fail(key, "must be a list of " + std::to_string(expected) + " numbers, got " + std::to_string(out.size()));
    }
    return out;
  }

  Vec3 vec3(const YAML::Node& node, const std::string& key) const {
    const std::vector<double> v = numbers(node, key, 3);
    return Vec3(v[0], v[1], v[2]);
  }

  std::string string(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || node.Scalar().empty()) fail(key, "must be a non-empty string");
    return node.Scalar();
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

}  // namespace

void Scenario::validate() const {
  using real::detail::requireInRange;
  real::detail::require(!world.empty(), "Scenario.world must name a world file or builtin:<name>, got an empty string");
  bounds.validate("Scenario.bounds");
  real::detail::requireFinite(start_p_W, "Scenario.start_p_W");
  real::detail::require(bounds.contains(start_p_W), "Scenario.start_p_W " + real::detail::toString(start_p_W) +
                                                  " must lie inside Scenario.bounds " + real::detail::toString(bounds.min) +
                                                  " .. " + real::detail::toString(bounds.max));
  real::detail::requireFinite(start_yaw, "Scenario.start_yaw");
  real::detail::require(h_fov > 0.0 && h_fov < 3.1, "Scenario.h_fov must be in (0, 3.1) rad, got " + real::detail::toString(h_fov));
  real::detail::require(v_fov > 0.0 && v_fov < 3.1, "Scenario.v_fov must be in (0, 3.1) rad, got " + real::detail::toString(v_fov));
  // The upper ends are ExplorerOptions::validate's: the scenario's values become its options.
  real::detail::requirePositive(max_range, "Scenario.max_range");
  requireInRange(max_range, 0.0, 100.0, "Scenario.max_range", "m");
  real::detail::requirePositive(trajectory_length, "Scenario.trajectory_length");
  requireInRange(trajectory_length, 0.0, 20.0, "Scenario.trajectory_length", "m");
  real::detail::requirePositive(resolution, "Scenario.resolution");
  requireInRange(resolution, 0.0, 5.0, "Scenario.resolution", "m");
  real::detail::requirePositive(yaw_rate_max, "Scenario.yaw_rate_max");
  requireInRange(yaw_rate_max, 0.0, 10.0, "Scenario.yaw_rate_max", "rad/s");
  real::detail::require(!v_max.empty(), "Scenario.v_max must hold at least one speed, got none");
  for (std::size_t i = 0; i < v_max.size(); ++i) {
    const std::string name = "Scenario.v_max[" + std::to_string(i) + "]";
    real::detail::requirePositive(v_max[i], name);
    requireInRange(v_max[i], 0.0, ExplorerOptions::kMaxSpeed, name, "m/s");
  }
  limits.validate("Scenario.limits");
  requireMapWithinLimits(bounds, resolution, limits, "Scenario");
}

Scenario loadScenario(const std::string& yaml_path) {
  std::error_code ec;
  real::detail::require(fs::is_regular_file(yaml_path, ec), "scenario '" + yaml_path + "' does not exist");
  const fs::path file = fs::absolute(yaml_path);
  const fs::path dir = file.parent_path();
  const YamlReader r(file.string());
  std::ifstream in(file);
  if (!in) throw Error("scenario '" + file.string() + "' cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  const YAML::Node root = real::detail::yaml::loadDocument(text.str(), "scenario '" + file.string() + "'");
  if (!root.IsMap()) throw Error("scenario '" + file.string() + "': must be a YAML mapping of keys");
  r.requireKeys(root, "", {"world", "model_path", "world_seed", "bounds", "start", "sensor", "trajectory_length",
                           "resolution", "yaw_rate_max", "v_max", "limits"});

  Scenario s;
  s.name = dir.filename().string();
  if (!root["world"]) r.fail("world", "is missing (the world file, or builtin:<name>)");
  s.world = r.string(root["world"], "world");
  if (s.world.rfind(kBuiltin, 0) != 0) {
    const fs::path world = fs::absolute(dir / s.world);
    if (!fs::is_regular_file(world, ec)) r.fail("world", "names '" + world.string() + "', which does not exist");
    s.world = world.string();
  }
  if (const YAML::Node m = root["model_path"]) {
    std::vector<std::string> paths;
    if (m.IsSequence()) {
      for (std::size_t i = 0; i < m.size(); ++i) paths.push_back(r.string(m[i], "model_path[" + std::to_string(i) + "]"));
    } else {
      paths.push_back(r.string(m, "model_path"));
    }
    for (const std::string& p : paths) {
      const fs::path folder = fs::absolute(dir / p);
      if (!fs::is_directory(folder, ec)) r.fail("model_path", "names '" + folder.string() + "', which is not a folder");
      s.model_paths.push_back(folder.string());
    }
  }
  if (const YAML::Node n = root["world_seed"]) {
    const double seed = r.number(n, "world_seed");
    if (!(seed >= 0.0 && seed < 9.007199254740992e15 && seed == static_cast<double>(static_cast<std::uint64_t>(seed)))) {
      r.fail("world_seed", "must be a non-negative integer, got '" + n.Scalar() + "'");
    }
    s.world_seed = static_cast<std::uint64_t>(seed);
  }
  if (const YAML::Node b = root["bounds"]) {
    r.requireKeys(b, "bounds", {"min", "max"});
    if (!b["min"] || !b["max"]) r.fail("bounds", "needs both min and max");
    s.bounds.min = r.vec3(b["min"], "bounds.min");
    s.bounds.max = r.vec3(b["max"], "bounds.max");
  }
  if (const YAML::Node st = root["start"]) {
    r.requireKeys(st, "start", {"position", "yaw"});
    if (st["position"]) s.start_p_W = r.vec3(st["position"], "start.position");
    if (st["yaw"]) s.start_yaw = r.number(st["yaw"], "start.yaw");
  }
  if (const YAML::Node se = root["sensor"]) {
    r.requireKeys(se, "sensor", {"fov_deg", "max_range"});
    if (se["fov_deg"]) {
      const std::vector<double> fov = r.numbers(se["fov_deg"], "sensor.fov_deg", 2);
      s.h_fov = fov[0] * kDegToRad;
      s.v_fov = fov[1] * kDegToRad;
    }
    if (se["max_range"]) s.max_range = r.number(se["max_range"], "sensor.max_range");
  }
  if (root["trajectory_length"]) s.trajectory_length = r.number(root["trajectory_length"], "trajectory_length");
  if (root["resolution"]) s.resolution = r.number(root["resolution"], "resolution");
  if (root["yaw_rate_max"]) s.yaw_rate_max = r.number(root["yaw_rate_max"], "yaw_rate_max");
  if (root["v_max"]) s.v_max = r.numbers(root["v_max"], "v_max", 0);
  if (const YAML::Node l = root["limits"]) {
    r.requireKeys(l, "limits", {"max_triangles", "max_voxels"});
    if (l["max_triangles"]) s.limits.max_triangles = r.count(l["max_triangles"], "limits.max_triangles");
    if (l["max_voxels"]) s.limits.max_voxels = r.count(l["max_voxels"], "limits.max_voxels");
  }
  try {
    s.validate();
  } catch (const Error& e) {
    throw Error("scenario '" + file.string() + "': " + e.what());
  }
  return s;
}

World loadScenarioWorld(const Scenario& scenario) {
  if (scenario.world.rfind(kBuiltin, 0) == 0) {
    return builtinWorld(scenario.world.substr(kBuiltin.size()), scenario.world_seed).world;
  }
  return loadWorld(scenario.world, scenario.model_paths, scenario.limits);
}

}  // namespace real::sim
