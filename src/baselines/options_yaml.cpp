#include "real/baselines/options_yaml.hpp"

#include <map>

#include "real/io/options_yaml.hpp"
#include "../io/yaml_fields.hpp"

namespace real {

namespace {

using namespace detail::yaml;

/// The one table of BaselineVehicle's fields, under `prefix` ("" or "vehicle.").
template <typename F>
void visitVehicle(const std::string& prefix, BaselineVehicle& v, CameraFields& cam, F&& f) {
  f(prefix + "bounds.min", v.bounds.min);
  f(prefix + "bounds.max", v.bounds.max);
  f(prefix + "v_max", v.v_max);
  f(prefix + "yaw_rate_max", v.yaw_rate_max);
  f(prefix + "vehicle_radius", v.vehicle_radius);
  f(prefix + "max_range", v.max_range);
  f(prefix + "trajectory_length", v.trajectory_length);
  f(prefix + "resolution", v.resolution);
  visitCamera(prefix + "camera.", cam, f);
  visitMap(prefix + "map.", v.map, f);
  f(prefix + "startup_free_radius", v.startup_free_radius);
  f(prefix + "spin_angle", v.spin_angle);
  f(prefix + "check_period", v.check_period);
  f(prefix + "sample_spacing", v.sample_spacing);
  f(prefix + "leg_acceleration_max", v.leg_acceleration_max);
}

template <typename F>
void visitNbvp(NbvpOptions& o, F&& f) {
  f("lambda", o.lambda);
  f("extension_range", o.extension_range);
  f("initial_nodes", o.initial_nodes);
  f("max_nodes", o.max_nodes);
  f("zero_gain", o.zero_gain);
  f("gain_range", o.gain_range);
  f("attempts_per_node", o.attempts_per_node);
  f("seed", o.seed);
}

template <typename F>
void visitNearestFrontier(NearestFrontierOptions& o, F&& f) {
  f("goal_distance", o.goal_distance);
  f("min_region_size", o.min_region_size);
  f("search_margin", o.search_margin);
  f("sweep_on_arrival", o.sweep_on_arrival);
  f("visited_radius", o.visited_radius);
  f("sweep_angle", o.sweep_angle);
  f("retarget_in_flight", o.retarget_in_flight);
  f("max_expansions", o.max_expansions);
}

/// Reads `yaml` into a copy of `defaults`: the struct's own table (`own`), then its vehicle's
/// under `prefix`; every key must be taken.
template <typename T, typename Own>
T parseWithVehicle(const std::string& yaml, const T& defaults, BaselineVehicle T::*vehicle, const std::string& prefix,
                   Own&& own) {
  std::map<std::string, YAML::Node> flat = parseFlat(yaml);
  T o = defaults;
  BaselineVehicle& v = o.*vehicle;
  CameraFields cam = cameraFieldsOf(v.camera);
  const CameraFields cam0 = cam;
  Reader r{flat};
  own(o, r);
  visitVehicle(prefix, v, cam, r);
  requireAllRead(flat);
  applyCameraFields(cam, cam0, v.camera);
  return o;
}

template <typename T, typename Own>
std::string dumpWithVehicle(const T& options, BaselineVehicle T::*vehicle, const std::string& prefix, Own&& own) {
  T o = options;
  CameraFields cam = cameraFieldsOf((o.*vehicle).camera);
  Writer w;
  own(o, w);
  visitVehicle(prefix, o.*vehicle, cam, w);
  return w.text();
}

/// BaselineVehicle on its own: a holder whose only field is the vehicle.
struct VehicleOnly {
  BaselineVehicle vehicle;
};
const auto kNoOwnFields = [](auto&, auto&) {};
const auto kNbvpFields = [](NbvpOptions& o, auto& f) { visitNbvp(o, f); };
const auto kNearestFrontierFields = [](NearestFrontierOptions& o, auto& f) { visitNearestFrontier(o, f); };

}  // namespace

BaselineVehicle parseBaselineVehicle(const std::string& yaml, const BaselineVehicle& defaults) {
  const BaselineVehicle v = parseWithVehicle(yaml, VehicleOnly{defaults}, &VehicleOnly::vehicle, "", kNoOwnFields).vehicle;
  v.validate("BaselineVehicle");
  return v;
}

BaselineVehicle loadBaselineVehicle(const std::string& path, const BaselineVehicle& defaults) {
  return loadOptionsFile(path, [&](const std::string& text) { return parseBaselineVehicle(text, defaults); });
}

std::string dumpBaselineVehicle(const BaselineVehicle& vehicle) {
  return dumpWithVehicle(VehicleOnly{vehicle}, &VehicleOnly::vehicle, "", kNoOwnFields);
}

void saveBaselineVehicle(const BaselineVehicle& vehicle, const std::string& path) {
  writeOptionsFile(path, dumpBaselineVehicle(vehicle));
}

NbvpOptions parseNbvpOptions(const std::string& yaml, const NbvpOptions& defaults) {
  const NbvpOptions o = parseWithVehicle(yaml, defaults, &NbvpOptions::vehicle, "vehicle.", kNbvpFields);
  o.validate();
  return o;
}

NbvpOptions loadNbvpOptions(const std::string& path, const NbvpOptions& defaults) {
  return loadOptionsFile(path, [&](const std::string& text) { return parseNbvpOptions(text, defaults); });
}

std::string dumpNbvpOptions(const NbvpOptions& options) {
  return dumpWithVehicle(options, &NbvpOptions::vehicle, "vehicle.", kNbvpFields);
}

void saveNbvpOptions(const NbvpOptions& options, const std::string& path) {
  writeOptionsFile(path, dumpNbvpOptions(options));
}

NearestFrontierOptions parseNearestFrontierOptions(const std::string& yaml, const NearestFrontierOptions& defaults) {
  const NearestFrontierOptions o =
      parseWithVehicle(yaml, defaults, &NearestFrontierOptions::vehicle, "vehicle.", kNearestFrontierFields);
  o.validate();
  return o;
}

NearestFrontierOptions loadNearestFrontierOptions(const std::string& path, const NearestFrontierOptions& defaults) {
  return loadOptionsFile(path, [&](const std::string& text) { return parseNearestFrontierOptions(text, defaults); });
}

std::string dumpNearestFrontierOptions(const NearestFrontierOptions& options) {
  return dumpWithVehicle(options, &NearestFrontierOptions::vehicle, "vehicle.", kNearestFrontierFields);
}

void saveNearestFrontierOptions(const NearestFrontierOptions& options, const std::string& path) {
  writeOptionsFile(path, dumpNearestFrontierOptions(options));
}

PlannerOptionsFile parsePlannerOptionsFile(const std::string& yaml, const ExplorerOptions& defaults) {
  YAML::Node root = loadDocument(yaml, kSource);
  PlannerOptionsFile file;
  if (root.IsMap()) {
    const auto take = [&root](const std::string& name, std::string& section) {
      const YAML::Node& lookup = root;  // const access: never adds the key
      const YAML::Node node = lookup[name];
      if (!node) return;
      detail::require(node.IsMap(), where(name) + " must be a mapping of keys to values");
      YAML::Emitter out;
      out << node;
      section = std::string(out.c_str()) + "\n";
      root.remove(name);
    };
    take("nbvp", file.nbvp);
    take("nearest_frontier", file.nearest_frontier);
  }
  file.explorer = explorerOptionsFrom(root, defaults);
  return file;
}

PlannerOptionsFile loadPlannerOptionsFile(const std::string& path, const ExplorerOptions& defaults) {
  return loadOptionsFile(path, [&](const std::string& text) { return parsePlannerOptionsFile(text, defaults); });
}

}  // namespace real
