// Gazebo SDF worlds into a World: libsdformat 12 for the SDF tree, assimp for mesh files.
#include "real/sim/world_loader.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <sdf/sdf.hh>

#include "real/core/error.hpp"
#include "real/sim/world_builder.hpp"

namespace real::sim {
namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d toIsometry(const ignition::math::Pose3d& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const auto& q = pose.Rot();
  T.linear() = Eigen::Quaterniond(q.W(), q.X(), q.Y(), q.Z()).normalized().toRotationMatrix();
  T.translation() = Vec3(pose.Pos().X(), pose.Pos().Y(), pose.Pos().Z());
  return T;
}

std::string joinErrors(const sdf::Errors& errors) {
  std::ostringstream os;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    const sdf::Error& e = errors[i];
    os << (i ? "; " : "") << e.Message();
    if (e.FilePath()) os << " [" << *e.FilePath() << (e.LineNumber() ? ":" + std::to_string(*e.LineNumber()) : "") << "]";
  }
  return os.str();
}

/// Removes terminal colour sequences (ESC [ ... m) from libsdformat's console text.
std::string stripAnsi(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\x1b' && i + 1 < text.size() && text[i + 1] == '[') {
      while (i < text.size() && text[i] != 'm') ++i;
      continue;
    }
    out += text[i];
  }
  return out;
}

/// Finds `model://NAME/rest` in the model folders; empty when absent.
std::string findModelUri(const std::string& uri, const std::vector<std::string>& model_paths) {
  const std::string scheme = "model://";
  if (uri.rfind(scheme, 0) != 0) return {};
  const std::string rest = uri.substr(scheme.size());
  for (const std::string& dir : model_paths) {
    const fs::path candidate = fs::path(dir) / rest;
    std::error_code ec;
    if (fs::exists(candidate, ec)) return candidate.string();
  }
  return {};
}

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Throws real::Error naming the file unless every <sdf version="..."> of the model.config of
/// each model the world includes (and the models they include, through model://NAME) is a
/// plain version such as 1.6. libsdformat 12 hands that string to ignition-math's
/// SemanticVersion, whose std::invalid_argument on "1.?" ends the process in std::terminate
/// (found by fuzz_world): refused here before libsdformat reads the world.
void requireModelConfigVersions(const std::string& world_file, const std::vector<std::string>& model_paths) {
  static const std::regex kUri("model://([^/<\"' \t\r\n]+)");
  static const std::regex kSdfTag("<sdf\\b[^>]*>");
  static const std::regex kVersion("version\\s*=\\s*['\"]([^'\"]*)['\"]");
  static const std::regex kPlain("[0-9]+(\\.[0-9]+){0,2}");
  std::vector<std::string> pending{world_file};
  std::set<std::string> seen;
  while (!pending.empty()) {
    const std::string text = readText(pending.back());
    pending.pop_back();
    for (auto it = std::sregex_iterator(text.begin(), text.end(), kUri); it != std::sregex_iterator(); ++it) {
      const std::string name = (*it)[1].str();
      if (!seen.insert(name).second) continue;
      for (const std::string& dir : model_paths) {
        const fs::path model = fs::path(dir) / name;
        std::error_code ec;
        if (!fs::is_regular_file(model / "model.config", ec)) continue;
        const std::string config = readText(model / "model.config");
        for (auto tag = std::sregex_iterator(config.begin(), config.end(), kSdfTag); tag != std::sregex_iterator(); ++tag) {
          const std::string t = tag->str();
          std::smatch version;
          if (std::regex_search(t, version, kVersion) && !std::regex_match(version[1].str(), kPlain)) {
            throw Error("loadWorld: '" + (model / "model.config").string() + "': <sdf version='" + version[1].str() +
                        "'> is not a version such as 1.6");
          }
        }
        for (const auto& entry : fs::directory_iterator(model, ec)) {
          if (entry.path().extension() == ".sdf") pending.push_back(entry.path().string());
        }
        break;
      }
    }
  }
}

/// Serialises loads and installs our resolver as libsdformat's process-wide find callback
/// (needed for includes nested inside included models) and captures its console output, both
/// restored when the load ends.
class SdfGlobalsGuard {
 public:
  SdfGlobalsGuard(std::function<std::string(const std::string&)> find, std::ostream* console)
      : lock_(mutex()) {
    sdf::ParserConfig& global = sdf::ParserConfig::GlobalConfig();
    old_find_ = global.FindFileCallback();
    global.SetFindCallback(std::move(find));
    auto& stream = sdf::Console::Instance()->GetMsgStream();
    old_console_ = stream.GetStream();
    stream.SetStream(console);
  }
  ~SdfGlobalsGuard() {
    sdf::ParserConfig::GlobalConfig().SetFindCallback(old_find_);
    sdf::Console::Instance()->GetMsgStream().SetStream(old_console_);
  }
  SdfGlobalsGuard(const SdfGlobalsGuard&) = delete;
  SdfGlobalsGuard& operator=(const SdfGlobalsGuard&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::function<std::string(const std::string&)> old_find_;
  std::ostream* old_console_ = nullptr;
};

/// A mesh file read once: vertices in the file's frame (node transforms and unit applied).
struct MeshData {
  std::vector<Vec3> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

void collectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, MeshData& out) {
  const aiMatrix4x4 T = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      const aiVector3D p = T * mesh.mVertices[i];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by aiProcess_Triangulate
      out.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                 base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collectNode(scene, *node.mChildren[c], T, out);
}

/// [B] what a triangle costs the simulator, for messages (docs/simulation.md, "Memory and time
/// guards": mesh import, the world's soup, Embree's and FCL's trees, the ground truth).
constexpr double kBytesPerTriangle = 800.0;

/// The triangle count of a binary STL from its header, when the file is one (its size is then
/// exactly 84 + 50 n bytes); nullopt for anything else.
std::optional<std::uint64_t> binaryStlTriangles(const std::string& file) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec || size < 84) return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  char header[84];
  if (!in.read(header, sizeof header)) return std::nullopt;
  const auto* b = reinterpret_cast<const unsigned char*>(header + 80);
  const std::uint64_t n = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint64_t>(b[3]) << 24);
  if (size != 84 + 50 * n) return std::nullopt;
  return n;
}

/// Throws real::Error when a world already holding `held` triangles cannot take `more`.
void requireRoom(std::size_t held, std::uint64_t more, std::size_t limit, const std::string& what) {
  if (more <= limit && held <= limit - more) return;
  char memory[32];
  std::snprintf(memory, sizeof memory, "%.1f GB", static_cast<double>(held + more) * kBytesPerTriangle / 1e9);
  throw Error("loadWorld: " + what + " brings the world to " + std::to_string(held + more) +
              " triangles (about " + memory + " in the simulator), more than SimulationLimits.max_triangles = " +
              std::to_string(limit) +
              ": simplify the mesh or raise the limit (scenario limits.max_triangles, real-explore --max-triangles)");
}

/// Whether `file` ends in .dae (any case).
bool isCollada(const std::string& file) {
  std::string ext = fs::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".dae";
}

/// Whether the attributes of a start tag (the text between its name and '>') hold
/// count="N" (or 'N') with N a non-negative integer.
bool hasCountAttribute(const std::string& attributes) {
  static const std::regex kCount(R"((^|\s)count\s*=\s*("\s*[0-9]+\s*"|'\s*[0-9]+\s*'))");
  return std::regex_search(attributes, kCount);
}

/// Throws real::Error naming the element and its line unless every number list of a Collada
/// file (<p>, <vcount>, <v>, <int_array>, <float_array>) holds only numbers, and every array
/// has the count attribute the Collada 1.4 schema requires of it. assimp 5.2 misreads an index
/// list with a stray character ("114[115": one byte changed in a 12 kB file, found by
/// fuzzing) and allocates 3 GB, and reads address 0 for a <float_array> without a count
/// (an attribute renamed "ncout", found the same way); both are refused here first.
void requireColladaNumberLists(const std::string& file, const std::string& what) {
  const std::string text = readText(file);
  const auto lineAt = [&](std::size_t k) {
    return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(k), '\n'));
  };
  struct List {
    const char* tag;
    const char* allowed;  // besides digits and white space
    bool counted;         // an array, whose count attribute the schema requires
  };
  static const List kLists[] = {{"p", "-", false},
                                {"vcount", "-", false},
                                {"v", "-", false},
                                {"int_array", "-", true},
                                {"float_array", "+-.eE", true}};
  for (const List& list : kLists) {
    const std::string open = std::string("<") + list.tag;
    const std::string close = std::string("</") + list.tag + ">";
    for (std::size_t at = text.find(open); at != std::string::npos; at = text.find(open, at + 1)) {
      const std::size_t after = at + open.size();
      if (after >= text.size() || (text[after] != '>' && !std::isspace(static_cast<unsigned char>(text[after])))) continue;
      const std::size_t begin = text.find('>', after);
      if (begin == std::string::npos) break;
      if (list.counted && !hasCountAttribute(text.substr(after, begin - after))) {
        throw Error("loadWorld: " + what + ": the Collada <" + list.tag + "> at line " + std::to_string(lineAt(at)) +
                    " has no count attribute (count=\"N\", the number of values it holds)");
      }
      if (text[begin - 1] == '/') continue;  // <p/>: empty
      const std::size_t end = text.find(close, begin);
      if (end == std::string::npos) break;  // assimp reports the unclosed element
      for (std::size_t k = begin + 1; k < end; ++k) {
        const unsigned char c = static_cast<unsigned char>(text[k]);
        if (std::isdigit(c) || std::isspace(c) || std::strchr(list.allowed, c) != nullptr) continue;
        throw Error("loadWorld: " + what + ": the Collada <" + list.tag + "> list at line " + std::to_string(lineAt(k)) +
                    " holds '" + std::string(1, static_cast<char>(c)) + "', which is not part of a number");
      }
      at = end;
    }
  }
}

/// Reads a mesh for a world that already holds `held` triangles, refusing it as soon as its size
/// is known to break `limit`: from a binary STL's header before reading it, from the face
/// count before assimp joins vertices (the costly step) for any other format.
MeshData readMesh(const std::string& file, const std::string& element, std::size_t held, std::size_t limit) {
  const std::string what = "mesh '" + file + "' of " + element;
  if (const auto n = binaryStlTriangles(file)) requireRoom(held, *n, limit, what + " (" + std::to_string(*n) + " triangles)");
  if (isCollada(file)) requireColladaNumberLists(file, what);
  Assimp::Importer importer;
  // Gazebo uses Collada vertices as stored, whatever <up_axis> says (../shared/worlds/README.md).
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(file, 0);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error("loadWorld: cannot read mesh '" + file + "' of " + element + ": " + importer.GetErrorString());
  }
  std::uint64_t faces = 0;  // triangles after triangulation: n - 2 per polygon of n corners
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) faces += mesh.mFaces[f].mNumIndices >= 3 ? mesh.mFaces[f].mNumIndices - 2 : 0;
  }
  requireRoom(held, faces, limit, what + " (" + std::to_string(faces) + " triangles)");
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error("loadWorld: cannot read mesh '" + file + "' of " + element + ": " + importer.GetErrorString());
  }
  MeshData data;
  collectNode(*scene, *scene->mRootNode, aiMatrix4x4(), data);
  if (data.triangles.empty()) throw Error("loadWorld: mesh '" + file + "' of " + element + " has no triangles");
  return data;
}

class Loader {
 public:
  Loader(std::string world_file, std::vector<std::string> model_paths, const SimulationLimits& limits)
      : world_file_(std::move(world_file)), model_paths_(std::move(model_paths)), limits_(limits) {}

  World run() {
    sdf::ParserConfig config;
    for (const std::string& dir : model_paths_) config.AddURIPath("model://", dir);
    auto find = [this](const std::string& uri) {
      std::string found = findModelUri(uri, model_paths_);
      if (found.empty()) unresolved_.push_back(uri);
      return found;
    };
    config.SetFindCallback(find);

    requireModelConfigVersions(world_file_, model_paths_);
    std::ostringstream console;
    sdf::Root root;
    sdf::Errors errors;
    {
      SdfGlobalsGuard guard(find, &console);
      errors = root.Load(world_file_, config);
    }
    if (!errors.empty()) {
      std::string what = "loadWorld: '" + world_file_ + "': " + joinErrors(errors);
      if (!unresolved_.empty()) what += " (unresolved: " + unresolved_.front() + ")";
      std::string details = stripAnsi(console.str());  // libsdformat's own diagnostics, e.g. the XML error
      while (!details.empty() && std::isspace(static_cast<unsigned char>(details.back()))) details.pop_back();
      if (!details.empty()) what += " | parser: " + details;
      throw Error(what);
    }
    if (root.WorldCount() == 0) throw Error("loadWorld: '" + world_file_ + "' has no <world> element");
    const sdf::World& sdf_world = *root.WorldByIndex(0);
    world_.name = sdf_world.Name();
    scanIgnored(sdf_world.Element(), sdf_world.Name());
    for (uint64_t i = 0; i < sdf_world.ModelCount(); ++i) {
      const sdf::Model& model = *sdf_world.ModelByIndex(i);
      addModel(model, resolve(model.SemanticPose(), "model '" + model.Name() + "'"), model.Name());
    }
    if (world_.triangles.empty()) throw Error("loadWorld: '" + world_file_ + "' has no collision geometry");
    return std::move(world_);
  }

 private:
  Eigen::Isometry3d resolve(const sdf::SemanticPose& pose, const std::string& element) const {
    ignition::math::Pose3d p;
    const sdf::Errors errors = pose.Resolve(p);
    if (!errors.empty()) throw Error("loadWorld: '" + world_file_ + "': pose of " + element + ": " + joinErrors(errors));
    return toIsometry(p);
  }

  /// Lists the lights, actors and plugins that the simulator ignores.
  void scanIgnored(const sdf::ElementPtr& element, const std::string& scope) {
    if (!element) return;
    for (sdf::ElementPtr child = element->GetFirstElement(); child; child = child->GetNextElement()) {
      const std::string& tag = child->GetName();
      const std::string name = child->HasAttribute("name") ? child->GetAttribute("name")->GetAsString() : "";
      if (tag == "light" || tag == "actor" || tag == "plugin") {
        world_.warnings.push_back(tag + " '" + scope + "::" + name + "' ignored (the simulator uses collision geometry only)");
      } else if (tag == "model" || tag == "link") {
        scanIgnored(child, scope + "::" + name);
      }
    }
  }

  void addModel(const sdf::Model& model, const Eigen::Isometry3d& T_WM, const std::string& scope) {
    for (uint64_t i = 0; i < model.ModelCount(); ++i) {
      const sdf::Model& nested = *model.ModelByIndex(i);
      const std::string name = scope + "::" + nested.Name();
      addModel(nested, T_WM * resolve(nested.SemanticPose(), "model '" + name + "'"), name);
    }
    for (uint64_t i = 0; i < model.LinkCount(); ++i) {
      const sdf::Link& link = *model.LinkByIndex(i);
      const std::string link_name = scope + "::" + link.Name();
      const Eigen::Isometry3d T_WL = T_WM * resolve(link.SemanticPose(), "link '" + link_name + "'");
      if (link.CollisionCount() == 0 && link.VisualCount() > 0) {
        world_.warnings.push_back("link '" + link_name + "' has visuals but no collision: invisible to the simulator");
      }
      for (uint64_t c = 0; c < link.CollisionCount(); ++c) {
        const sdf::Collision& collision = *link.CollisionByIndex(c);
        const std::string name = link_name + "::" + collision.Name();
        addCollision(collision, T_WL * resolve(collision.SemanticPose(), "collision '" + name + "'"), name);
      }
    }
  }

  void addCollision(const sdf::Collision& collision, const Eigen::Isometry3d& T_WS, const std::string& name) {
    const std::string element = "collision '" + name + "'";
    addGeometry(collision, T_WS, name, element);
    // A primitive adds at most a few hundred triangles: checked once it is in.
    requireRoom(world_.triangles.size(), 0, limits_.max_triangles, "'" + world_file_ + "': " + element);
  }

  void addGeometry(const sdf::Collision& collision, const Eigen::Isometry3d& T_WS, const std::string& name,
                   const std::string& element) {
    const sdf::Geometry* geometry = collision.Geom();
    const sdf::GeometryType type = geometry ? geometry->Type() : sdf::GeometryType::EMPTY;
    switch (type) {
      case sdf::GeometryType::BOX: {
        const auto s = geometry->BoxShape()->Size();
        addBox(world_, name, T_WS, Vec3(s.X(), s.Y(), s.Z()));
        return;
      }
      case sdf::GeometryType::CYLINDER:
        addCylinder(world_, name, T_WS, geometry->CylinderShape()->Radius(), geometry->CylinderShape()->Length());
        return;
      case sdf::GeometryType::SPHERE:
        addSphere(world_, name, T_WS, geometry->SphereShape()->Radius());
        return;
      case sdf::GeometryType::PLANE: {
        const sdf::Plane& plane = *geometry->PlaneShape();
        const auto n = plane.Normal();
        const Vec3 n_S = Vec3(n.X(), n.Y(), n.Z()).normalized();
        Eigen::Isometry3d T_SP = Eigen::Isometry3d::Identity();  // plane frame: z along the normal
        T_SP.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n_S).toRotationMatrix();
        addPlane(world_, name, T_WS * T_SP, Eigen::Vector2d(plane.Size().X(), plane.Size().Y()));
        return;
      }
      case sdf::GeometryType::MESH:
        addMeshGeometry(*geometry->MeshShape(), T_WS, name, element);
        return;
      default:
        throw Error("loadWorld: '" + world_file_ + "': " + element + " has unsupported geometry" +
                    (geometry && geometry->Element() && geometry->Element()->GetFirstElement()
                         ? " <" + geometry->Element()->GetFirstElement()->GetName() + ">"
                         : " (none)") +
                    "; supported: box, cylinder, sphere, plane, mesh");
    }
  }

  void addMeshGeometry(const sdf::Mesh& mesh, const Eigen::Isometry3d& T_WS, const std::string& name,
                       const std::string& element) {
    const std::string file = resolveMeshUri(mesh, element);
    auto cached = meshes_.find(file);
    const std::string where = "'" + world_file_ + "': " + element;
    if (cached == meshes_.end()) {
      cached = meshes_.emplace(file, readMesh(file, where, world_.triangles.size(), limits_.max_triangles)).first;
    }
    // Each use of a mesh is a copy in the world's soup.
    requireRoom(world_.triangles.size(), cached->second.triangles.size(), limits_.max_triangles,
                "mesh '" + file + "' of " + where + " (" + std::to_string(cached->second.triangles.size()) + " triangles)");
    const auto s = mesh.Scale();
    const Vec3 scale(s.X(), s.Y(), s.Z());
    real::detail::require(scale.allFinite() && (scale.array() != 0.0).all(),
                    "loadWorld: '" + world_file_ + "': " + element + " mesh scale must be finite and non-zero, got " +
                        real::detail::toString(scale));
    std::vector<Vec3> vertices_S;
    vertices_S.reserve(cached->second.vertices.size());
    for (const Vec3& p : cached->second.vertices) vertices_S.push_back(p.cwiseProduct(scale));
    addMesh(world_, name, T_WS, vertices_S, cached->second.triangles);
    world_.shapes.back().size = scale;
  }

  std::string resolveMeshUri(const sdf::Mesh& mesh, const std::string& element) const {
    const std::string uri = mesh.Uri();
    std::string file;
    if (uri.rfind("model://", 0) == 0) {
      file = findModelUri(uri, model_paths_);
    } else {
      fs::path p = uri.rfind("file://", 0) == 0 ? fs::path(uri.substr(7)) : fs::path(uri);
      if (p.is_relative() && !mesh.FilePath().empty()) p = fs::path(mesh.FilePath()).parent_path() / p;
      std::error_code ec;
      if (fs::exists(p, ec)) file = p.string();
    }
    if (file.empty()) {
      std::string dirs;
      for (const std::string& d : model_paths_) dirs += (dirs.empty() ? "" : ", ") + d;
      throw Error("loadWorld: '" + world_file_ + "': " + element + " mesh '" + uri + "' not found (model paths: " +
                  (dirs.empty() ? "none" : dirs) + ")");
    }
    return file;
  }

  std::string world_file_;
  std::vector<std::string> model_paths_;
  std::vector<std::string> unresolved_;
  std::map<std::string, MeshData> meshes_;
  SimulationLimits limits_;
  World world_;
};

}  // namespace

World loadWorld(const std::string& path, const std::vector<std::string>& model_paths, const SimulationLimits& limits) {
  limits.validate();
  std::error_code ec;
  real::detail::require(fs::is_regular_file(path, ec), "loadWorld: world file '" + path + "' does not exist");
  std::vector<std::string> dirs;
  for (const std::string& dir : model_paths) {
    real::detail::require(fs::is_directory(dir, ec), "loadWorld: model path '" + dir + "' is not a directory");
    dirs.push_back(fs::absolute(dir).string());
  }
  return Loader(fs::absolute(path).string(), std::move(dirs), limits).run();
}

}  // namespace real::sim
