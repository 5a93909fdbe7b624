#pragma once
// What the options documents share (private to real::yaml): one table of fields per struct,
// walked by a Reader (YAML -> struct) and a Writer (struct -> YAML), so the two never disagree.

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

#include <yaml-cpp/yaml.h>

#include "real/core/error.hpp"
#include "real/core/types.hpp"
#include "real/explorer/explorer_options.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/occupancy_map.hpp"
#include "real/trajectory/peacock_bank.hpp"
#include "yaml_document.hpp"

namespace real::detail::yaml {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Camera fields as a user writes them; converted to and from PinholeCamera.
struct CameraFields {
  int width = 0, height = 0;
  double h_fov_deg = 0, v_fov_deg = 0, max_range = 0;
};

/// `deg` to 12 significant digits. A PinholeCamera keeps focal lengths, not angles: the field of
/// view written out is recomputed through atan, read back through tan, and those two do not
/// invert each other to the last bit (a vertical field of view of 86.948332402804382 deg was
/// written back as 86.948332402804368). Twelve digits are far finer than any camera is known
/// (1e-10 deg) and make a written document read back to itself.
inline double roundedDegrees(double deg) {
  if (!std::isfinite(deg) || deg == 0.0) return deg;
  std::ostringstream os;
  os.precision(12);
  os << deg;
  return std::stod(os.str());
}

inline CameraFields cameraFieldsOf(const PinholeCamera& c) {
  return CameraFields{c.width, c.height, roundedDegrees(c.horizontalFov() / kDeg),
                      roundedDegrees(c.verticalFov() / kDeg), c.max_range};
}

/// The camera rebuilt from `cam` when a field differs from `cam0` (what it was before reading).
inline void applyCameraFields(const CameraFields& cam, const CameraFields& cam0, PinholeCamera& camera) {
  if (cam.width != cam0.width || cam.height != cam0.height || cam.h_fov_deg != cam0.h_fov_deg ||
      cam.v_fov_deg != cam0.v_fov_deg) {
    camera = PinholeCamera::fromFov(cam.h_fov_deg * kDeg, cam.v_fov_deg * kDeg, cam.width, cam.height,
                                    camera.max_range);
  }
}

/// The camera keys (prefix "camera." or "vehicle.camera.").
template <typename F>
void visitCamera(const std::string& prefix, CameraFields& cam, F&& f) {
  f(prefix + "width", cam.width);
  f(prefix + "height", cam.height);
  f(prefix + "h_fov_deg", cam.h_fov_deg);
  f(prefix + "v_fov_deg", cam.v_fov_deg);
}

/// The map keys (prefix "map." or "vehicle.map."); bounds, resolution and range are the owner's.
template <typename F>
void visitMap(const std::string& prefix, OccupancyMapOptions& m, F&& f) {
  f(prefix + "clear_no_return", m.clear_no_return);
  f(prefix + "insertion", m.insertion);
  f(prefix + "prob_hit", m.prob_hit);
  f(prefix + "prob_miss", m.prob_miss);
  f(prefix + "clamp_min", m.clamp_min);
  f(prefix + "clamp_max", m.clamp_max);
  f(prefix + "occupancy_threshold", m.occupancy_threshold);
}

inline std::string where(const std::string& key) { return "options key '" + key + "'"; }

/// What a value is, for a message: 'text' for a scalar, else its kind.
inline std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

/// Every leaf of a mapping as "section.field" -> value. `node` must have passed checkDocument
/// (scalar keys, bounded depth), which keeps this recursion finite.
inline void flatten(const YAML::Node& node, const std::string& prefix, std::map<std::string, YAML::Node>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string& key = kv.first.Scalar();
      flatten(kv.second, prefix.empty() ? key : prefix + "." + key, out);
    }
  } else {
    out[prefix] = node;
  }
}

constexpr const char* kSource = "options YAML";

/// The flattened document `root` (empty for an empty document). Throws real::Error when it is
/// not a mapping. `root` must have passed checkDocument.
inline std::map<std::string, YAML::Node> flattenDocument(const YAML::Node& root) {
  std::map<std::string, YAML::Node> flat;
  if (!root || root.IsNull()) return flat;
  require(root.IsMap(), "options YAML must be a mapping of keys to values");
  flatten(root, "", flat);
  return flat;
}

/// The flattened document of `yaml` (empty for an empty document). Throws real::Error naming
/// the line when the text is malformed, not a mapping, repeats a key or nests too deep.
inline std::map<std::string, YAML::Node> parseFlat(const std::string& yaml) {
  return flattenDocument(loadDocument(yaml, kSource));
}

/// Throws real::Error naming the first key no table took.
inline void requireAllRead(const std::map<std::string, YAML::Node>& flat) {
  if (!flat.empty()) throw Error("unknown " + where(flat.begin()->first));
}

/// Takes each visited key out of `flat` and stores its value. Every error names the key, the
/// value as written and what was expected. (Not the line: the baselines' sections reach their
/// parsers re-emitted, so a line would point into text the user never wrote.)
struct Reader {
  std::map<std::string, YAML::Node>& flat;

  template <typename T>
  void operator()(const std::string& key, T& value) {
    const auto it = flat.find(key);
    if (it == flat.end()) return;
    const YAML::Node node = it->second;
    flat.erase(it);
    read(node, value, key);
  }

  /// `n` as a T, or real::Error "<key> must be <expected>, got <value>".
  template <typename T>
  static T as(const YAML::Node& n, const std::string& key, const char* expected) {
    if (n.IsScalar()) {
      try {
        return n.as<T>();
      } catch (const YAML::Exception&) {
      }
    }
    throw Error(where(key) + " must be " + expected + ", got " + describe(n));
  }
  static double number(const YAML::Node& n, const std::string& key) {
    const double v = as<double>(n, key, "a number");
    if (!std::isfinite(v)) throw Error(where(key) + " must be a finite number, got " + describe(n));
    return v;
  }

  static void read(const YAML::Node& n, double& v, const std::string& key) { v = number(n, key); }
  static void read(const YAML::Node& n, int& v, const std::string& key) {
    v = as<int>(n, key, "an integer (32-bit)");
  }
  static void read(const YAML::Node& n, bool& v, const std::string& key) { v = as<bool>(n, key, "true or false"); }
  template <typename U, std::enable_if_t<std::is_unsigned_v<U> && !std::is_same_v<U, bool>, int> = 0>
  static void read(const YAML::Node& n, U& v, const std::string& key) {
    v = as<U>(n, key, "an integer >= 0");  // yaml-cpp refuses a negative number for an unsigned type
  }
  static void read(const YAML::Node& n, std::optional<double>& v, const std::string& key) {
    if (n.IsNull()) v.reset(); else v = number(n, key);
  }
  static void read(const YAML::Node& n, InsertionMode& v, const std::string& key) {
    const std::string name = as<std::string>(n, key, "'downsampled' or 'exact'");
    if (name == "downsampled") v = InsertionMode::Downsampled;
    else if (name == "exact") v = InsertionMode::Exact;
    else throw Error(where(key) + " must be 'downsampled' or 'exact', got '" + name + "'");
  }
  static void read(const YAML::Node& n, HeadingMode& v, const std::string& key) {
    const std::string name = as<std::string>(n, key, "'lead' or 'follow-velocity'");
    if (name == toString(HeadingMode::Lead)) v = HeadingMode::Lead;
    else if (name == toString(HeadingMode::FollowVelocity)) v = HeadingMode::FollowVelocity;
    else throw Error(where(key) + " must be 'lead' or 'follow-velocity', got '" + name + "'");
  }
  static void read(const YAML::Node& n, TargetChoice& v, const std::string& key) {
    const std::string name = as<std::string>(n, key, "'gain', 'tour' or 'gain-then-tour'");
    if (name == toString(TargetChoice::Gain)) v = TargetChoice::Gain;
    else if (name == toString(TargetChoice::Tour)) v = TargetChoice::Tour;
    else if (name == toString(TargetChoice::GainThenTour)) v = TargetChoice::GainThenTour;
    else throw Error(where(key) + " must be 'gain', 'tour' or 'gain-then-tour', got '" + name + "'");
  }
  static void read(const YAML::Node& n, Vec3& v, const std::string& key) {
    require(n.IsSequence() && n.size() == 3, where(key) + " must be a list of 3 numbers, got " +
                                                 (n.IsSequence() ? std::to_string(n.size()) + " values" : describe(n)));
    for (int i = 0; i < 3; ++i) v(i) = number(n[i], key + "[" + std::to_string(i) + "]");
  }
};

/// Builds the nested document from the visited keys ("a.b.c" -> a: {b: {c: value}}).
struct Writer {
  YAML::Node root = YAML::Node(YAML::NodeType::Map);

  template <typename T>
  void operator()(const std::string& key, const T& value) {
    YAML::Node v;
    if constexpr (std::is_same_v<T, Vec3>) {
      v = YAML::Node(YAML::NodeType::Sequence);
      v.SetStyle(YAML::EmitterStyle::Flow);
      for (int i = 0; i < 3; ++i) v.push_back(value(i));
    } else if constexpr (std::is_same_v<T, HeadingMode> || std::is_same_v<T, TargetChoice>) {
      v = YAML::Node(std::string(toString(value)));
    } else if constexpr (std::is_same_v<T, InsertionMode>) {
      v = YAML::Node(std::string(value == InsertionMode::Exact ? "exact" : "downsampled"));
    } else if constexpr (std::is_same_v<T, std::optional<double>>) {
      v = value ? YAML::Node(*value) : YAML::Node(YAML::NodeType::Null);
    } else {
      v = YAML::Node(value);
    }
    insert(root, key, v);
  }

  std::string text() const {
    YAML::Emitter out;
    out << root;
    return std::string(out.c_str()) + "\n";
  }

 private:
  static void insert(YAML::Node node, const std::string& key, const YAML::Node& v) {
    const std::size_t dot = key.find('.');
    if (dot == std::string::npos) {
      node[key] = v;
      return;
    }
    const std::string head = key.substr(0, dot);
    if (!node[head]) node[head] = YAML::Node(YAML::NodeType::Map);
    insert(node[head], key.substr(dot + 1), v);
  }
};

/// The text of an options file. Throws real::Error naming the file when it cannot be read.
inline std::string readOptionsFile(const std::string& path) {
  std::ifstream in(path);
  require(static_cast<bool>(in), "cannot read options file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Writes `text` to `path`. Throws real::Error naming the file on failure.
inline void writeOptionsFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  require(static_cast<bool>(out), "cannot write options file '" + path + "'");
  out << text;
  require(static_cast<bool>(out), "cannot write options file '" + path + "'");
}

/// parse(text) of the file at `path`; an error names the file.
template <typename Parse>
auto loadOptionsFile(const std::string& path, Parse&& parse) {
  const std::string text = readOptionsFile(path);
  try {
    return parse(text);
  } catch (const Error& e) {
    throw Error("options file '" + path + "': " + e.what());
  }
}

/// ExplorerOptions from a document that passed checkDocument (options_yaml.cpp); the result is
/// validated. parsePlannerOptionsFile hands it the file's tree minus its baseline sections, so
/// the lines yaml-cpp recorded survive into the messages.
ExplorerOptions explorerOptionsFrom(const YAML::Node& root, const ExplorerOptions& defaults);

}  // namespace real::detail::yaml
