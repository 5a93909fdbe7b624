#include "real/io/options_yaml.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <type_traits>

#include <yaml-cpp/yaml.h>

namespace real {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Camera fields as a user writes them; converted to and from PinholeCamera.
struct CameraFields {
  int width = 0, height = 0;
  double h_fov_deg = 0, v_fov_deg = 0, max_range = 0;
};

/// The one table of every option, used by both reading and writing so they cannot disagree.
template <typename F>
void visitFields(ExplorerOptions& o, CameraFields& cam, F&& f) {
  f("bounds.min", o.bounds.min);
  f("bounds.max", o.bounds.max);
  f("v_max", o.v_max);
  f("yaw_rate_max", o.yaw_rate_max);
  f("vehicle_radius", o.vehicle_radius);
  f("max_range", o.max_range);
  f("trajectory_length", o.trajectory_length);
  f("resolution", o.resolution);
  f("loop_closing", o.loop_closing);
  f("return_home", o.return_home);
  f("tracking_tolerance", o.tracking_tolerance);
  f("replan_fraction", o.replan_fraction);
  f("global_check_period", o.global_check_period);
  f("abort_new_frontier", o.abort_new_frontier);
  f("min_cluster_size", o.min_cluster_size);
  f("max_cluster_visits", o.max_cluster_visits);
  f("escape.max_distance", o.escape.max_distance);
  f("escape.step", o.escape.step);
  f("escape.headings", o.escape.headings);
  f("escape.speed", o.escape.speed);
  f("camera.width", cam.width);
  f("camera.height", cam.height);
  f("camera.h_fov_deg", cam.h_fov_deg);
  f("camera.v_fov_deg", cam.v_fov_deg);
  f("startup.spin_angle", o.startup.spin_angle);
  f("startup.free_radius", o.startup.free_radius);
  f("map.clear_no_return", o.map.clear_no_return);
  f("map.insertion", o.map.insertion);
  f("map.prob_hit", o.map.prob_hit);
  f("map.prob_miss", o.map.prob_miss);
  f("map.clamp_min", o.map.clamp_min);
  f("map.clamp_max", o.map.clamp_max);
  f("map.occupancy_threshold", o.map.occupancy_threshold);
  f("clusters.max_radius", o.clusters.max_radius);
  f("peacock.pitch_samples", o.peacock.pitch_samples);
  f("peacock.pitch_spread", o.peacock.pitch_spread);
  f("peacock.yaw_samples", o.peacock.yaw_samples);
  f("peacock.yaw_spread", o.peacock.yaw_spread);
  f("peacock.second_yaw_samples", o.peacock.second_yaw_samples);
  f("peacock.second_yaw_spread", o.peacock.second_yaw_spread);
  f("peacock.sample_spacing", o.peacock.sample_spacing);
  f("peacock.max_speed_ratio", o.peacock.max_speed_ratio);
  f("peacock.max_duration_stretch", o.peacock.max_duration_stretch);
  f("local.gamma", o.local.gamma);
  f("local.lambda", o.local.lambda);
  f("graph.node_spacing", o.graph.node_spacing);
  f("global.zeta", o.global.zeta);
  f("global.sight_radius", o.global.sight_radius);
  f("global.sight_stop_distance", o.global.sight_stop_distance);
  f("global.sight_point_nodes", o.global.sight_point_nodes);
  // The graph flights (global, loop-closing, home) share global.flight; one dot per key.
  f("flight.speed_factor", o.global.flight.speed_factor);
  f("flight.max_time_stretches", o.global.flight.max_time_stretches);
  f("flight.sample_spacing", o.global.flight.refinement.sample_spacing);
  f("flight.max_repair_iterations", o.global.flight.refinement.max_repair_iterations);
  f("loop.tau_slope", o.loop.tau_slope);
  f("loop.tau_offset", o.loop.tau_offset);
  f("loop.kappa_slope", o.loop.kappa_slope);
  f("loop.kappa_offset", o.loop.kappa_offset);
  f("loop.suppress_repeats", o.loop.suppress_repeats);
}

void flatten(const YAML::Node& node, const std::string& prefix, std::map<std::string, YAML::Node>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      flatten(kv.second, prefix.empty() ? key : prefix + "." + key, out);
    }
  } else {
    out[prefix] = node;
  }
}

std::string where(const std::string& key) { return "options key '" + key + "'"; }

struct Reader {
  std::map<std::string, YAML::Node>& flat;

  template <typename T>
  void operator()(const std::string& key, T& value) {
    const auto it = flat.find(key);
    if (it == flat.end()) return;
    const YAML::Node node = it->second;
    flat.erase(it);
    try {
      read(node, value, key);
    } catch (const YAML::Exception& e) {
      throw Error(where(key) + ": " + e.msg);
    }
  }

  static void read(const YAML::Node& n, double& v, const std::string&) { v = n.as<double>(); }
  static void read(const YAML::Node& n, int& v, const std::string&) { v = n.as<int>(); }
  static void read(const YAML::Node& n, bool& v, const std::string&) { v = n.as<bool>(); }
  static void read(const YAML::Node& n, std::optional<double>& v, const std::string&) {
    if (n.IsNull()) v.reset(); else v = n.as<double>();
  }
  static void read(const YAML::Node& n, InsertionMode& v, const std::string& key) {
    const std::string name = n.as<std::string>();
    if (name == "downsampled") v = InsertionMode::Downsampled;
    else if (name == "exact") v = InsertionMode::Exact;
    else throw Error(where(key) + " must be 'downsampled' or 'exact', got '" + name + "'");
  }
  static void read(const YAML::Node& n, Vec3& v, const std::string& key) {
    detail::require(n.IsSequence() && n.size() == 3, where(key) + " must be a list of 3 numbers");
    for (int i = 0; i < 3; ++i) v(i) = n[i].as<double>();
  }
};

struct Writer {
  YAML::Node root = YAML::Node(YAML::NodeType::Map);

  template <typename T>
  void operator()(const std::string& key, const T& value) {
    YAML::Node v;
    if constexpr (std::is_same_v<T, Vec3>) {
      v = YAML::Node(YAML::NodeType::Sequence);
      v.SetStyle(YAML::EmitterStyle::Flow);
      for (int i = 0; i < 3; ++i) v.push_back(value(i));
    } else if constexpr (std::is_same_v<T, InsertionMode>) {
      v = YAML::Node(std::string(value == InsertionMode::Exact ? "exact" : "downsampled"));
    } else if constexpr (std::is_same_v<T, std::optional<double>>) {
      v = value ? YAML::Node(*value) : YAML::Node(YAML::NodeType::Null);
    } else {
      v = YAML::Node(value);
    }
    // Keys have at most one dot ("section.field").
    const std::size_t dot = key.find('.');
    if (dot == std::string::npos) {
      root[key] = v;
    } else {
      root[key.substr(0, dot)][key.substr(dot + 1)] = v;
    }
  }
};

CameraFields cameraFieldsOf(const PinholeCamera& c) {
  return CameraFields{c.width, c.height, c.horizontalFov() / kDeg, c.verticalFov() / kDeg, c.max_range};
}

}  // namespace

ExplorerOptions parseExplorerOptions(const std::string& yaml, const ExplorerOptions& defaults) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw Error("options YAML is malformed: " + e.msg);
  }
  ExplorerOptions o = defaults;
  CameraFields cam = cameraFieldsOf(o.camera);
  const CameraFields cam0 = cam;
  if (!root.IsNull()) {
    detail::require(root.IsMap(), "options YAML must be a mapping of keys to values");
    std::map<std::string, YAML::Node> flat;
    flatten(root, "", flat);
    visitFields(o, cam, Reader{flat});
    if (!flat.empty()) throw Error("unknown " + where(flat.begin()->first));
  }
  if (cam.width != cam0.width || cam.height != cam0.height || cam.h_fov_deg != cam0.h_fov_deg ||
      cam.v_fov_deg != cam0.v_fov_deg) {
    o.camera = PinholeCamera::fromFov(cam.h_fov_deg * kDeg, cam.v_fov_deg * kDeg, cam.width, cam.height,
                                      o.camera.max_range);
  }
  o.validate();
  return o;
}

ExplorerOptions loadExplorerOptions(const std::string& path, const ExplorerOptions& defaults) {
  std::ifstream in(path);
  detail::require(static_cast<bool>(in), "cannot read options file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return parseExplorerOptions(ss.str(), defaults);
  } catch (const Error& e) {
    throw Error("options file '" + path + "': " + e.what());
  }
}

std::string dumpExplorerOptions(const ExplorerOptions& options) {
  ExplorerOptions o = options;
  CameraFields cam = cameraFieldsOf(o.camera);
  Writer w;
  visitFields(o, cam, w);
  YAML::Emitter out;
  out << w.root;
  return std::string(out.c_str()) + "\n";
}

void saveExplorerOptions(const ExplorerOptions& options, const std::string& path) {
  std::ofstream out(path);
  detail::require(static_cast<bool>(out), "cannot write options file '" + path + "'");
  out << dumpExplorerOptions(options);
  detail::require(static_cast<bool>(out), "cannot write options file '" + path + "'");
}

}  // namespace real
