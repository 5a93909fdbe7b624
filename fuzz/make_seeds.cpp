// Writes the fuzz targets' seed corpora (docs/reliability.md) into OUT/<target>/, generated at
// build time from ../shared/worlds (when present), the tests' inputs and the library itself,
// so that nothing generated is stored in the repository:
//   options_yaml  the dumps of every options document (defaults and a changed copy), a planner
//                 file with both baseline sections, the tests' bad section file, hand-written
//                 snippets
//   scenario      ../shared/worlds/*/scenario.yaml (world renamed to the target's w.world),
//                 built-in scenarios, and snippets
//   world         ../shared/worlds/small_maze with its models; pittsburgh_mine with its mesh cut
//                 to 60 triangles (re-exported as Collada by assimp); primitives, OBJ and STL
//   integrate     depth frames rendered in the built-in maze and the shared small maze, clouds
//   explorer      sessions in rooms with the small maze's first walls, flown as a host does
// Usage: real_fuzz_seeds OUT SHARED_WORLDS_DIR SOURCE_DIR
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include "fuzz_bytes.hpp"
#include "fuzz_explorer_input.hpp"
#include "fuzz_files.hpp"
#include "real/baselines/options_yaml.hpp"
#include "real/io/options_yaml.hpp"
#include "real/sim/builtin_worlds.hpp"
#include "real/sim/depth_camera.hpp"
#include "real/sim/world_loader.hpp"

namespace fs = std::filesystem;
using real::Vec3;
using real::fuzz::ByteWriter;

namespace {

int written = 0;

void seed(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
  ++written;
}

void seed(const fs::path& dir, const std::string& name, const ByteWriter& w) {
  seed(dir, name, std::string(w.bytes().begin(), w.bytes().end()));
}

std::string readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string indent(const std::string& text) {
  std::string out, line;
  std::istringstream in(text);
  while (std::getline(in, line)) out += "  " + line + "\n";
  return out;
}

real::Aabb maze() { return real::Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)}; }

void optionsSeeds(const fs::path& out, const fs::path& source) {
  real::ExplorerOptions o;
  o.bounds = maze();
  seed(out, "defaults.yaml", real::dumpExplorerOptions(o));
  real::ExplorerOptions changed = o;
  changed.v_max = 2.5;
  changed.loop_closing = false;
  changed.startup.free_radius = 0.5;
  changed.peacock_yaw_spread = 0.2;
  changed.map.insertion = real::InsertionMode::Exact;
  changed.abort_back_min_cells = 20;
  seed(out, "changed.yaml", real::dumpExplorerOptions(changed));
  real::NbvpOptions nbvp;
  nbvp.vehicle.bounds = maze();
  real::NearestFrontierOptions nf;
  nf.vehicle.bounds = maze();
  seed(out, "planner_file.yaml", "vehicle_radius: 0.45\nnbvp:\n" + indent(real::dumpNbvpOptions(nbvp)) +
                                     "nearest_frontier:\n" + indent(real::dumpNearestFrontierOptions(nf)));
  seed(out, "baseline_vehicle.yaml", real::dumpBaselineVehicle(nbvp.vehicle));
  const fs::path bad = source / "tests" / "tools" / "bad_nbvp_section.yaml";
  if (fs::exists(bad)) seed(out, "bad_nbvp_section.yaml", readFile(bad));
  seed(out, "snippet_flow.yaml", "bounds: {min: [0, 0, 0], max: [10, 8, 3]}\nlocal: {gamma: 2, lambda: 1}\n");
  seed(out, "snippet_anchor.yaml", "escape: &e {speed: 0.4}\nflight: {speed_factor: 1.1, sample_spacing: 0.05}\n");
  seed(out, "snippet_null.yaml", "startup:\n  free_radius: ~\npeacock:\n  yaw_spread: null\n");
}

void scenarioSeeds(const fs::path& out, const fs::path& worlds) {
  for (const char* name : {"small_maze", "pittsburgh_mine"}) {
    const fs::path file = worlds / name / "scenario.yaml";
    if (!fs::exists(file)) continue;
    std::string text = readFile(file);
    const std::size_t at = text.find("world: ");
    if (at != std::string::npos) text.replace(at, text.find('\n', at) - at, "world: w.world");
    seed(out, std::string(name) + ".yaml", text);
  }
  seed(out, "builtin_maze.yaml", "world: builtin:maze\nworld_seed: 3\nv_max: [0.75, 1.5]\n");
  seed(out, "builtin_beams.yaml", "world: builtin:beams\nlimits: {max_triangles: 5000, max_voxels: 100000}\n");
  seed(out, "full.yaml",
       "world: w.world\nmodel_path: [models]\nbounds:\n  min: [0, 0, 0]\n  max: [10, 8, 3]\nstart: {position: [1, 1, 1], "
       "yaw: 0.5}\nsensor:\n  fov_deg: [80, 60]\n  max_range: 5\ntrajectory_length: 2\nresolution: 0.2\n"
       "yaw_rate_max: 0.8\nv_max: 1.25\n");
}

std::string marker(const std::string& path) { return std::string(real::fuzz::kFileMarker) + path + "\n"; }

/// `world` with every file under its models/ folder appended (model.sdf, model.config, meshes
/// of at most `max_mesh_bytes`).
std::string packWorld(const fs::path& world_file, const fs::path& models, std::size_t max_mesh_bytes) {
  std::string text = readFile(world_file);
  if (!text.empty() && text.back() != '\n') text += '\n';
  if (!fs::is_directory(models)) return text;
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(models)) {
    if (entry.is_regular_file() && entry.file_size() <= max_mesh_bytes) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    text += marker("models/" + fs::relative(f, models).generic_string()) + readFile(f);
    if (text.back() != '\n') text += '\n';
  }
  return text;
}

/// `m` cut to its first `faces` faces and the vertices they use (per-vertex arrays other than
/// the positions are dropped; the face array keeps its size, so the scene still frees it).
void cutTo(aiMesh& m, unsigned faces) {
  std::vector<int> remap(m.mNumVertices, -1);
  std::vector<aiVector3D> kept;
  const unsigned n = std::min(m.mNumFaces, faces);
  for (unsigned f = 0; f < n; ++f) {
    for (unsigned k = 0; k < m.mFaces[f].mNumIndices; ++k) {
      unsigned& index = m.mFaces[f].mIndices[k];
      if (remap[index] < 0) {
        remap[index] = static_cast<int>(kept.size());
        kept.push_back(m.mVertices[index]);
      }
      index = static_cast<unsigned>(remap[index]);
    }
  }
  m.mNumFaces = n;
  std::copy(kept.begin(), kept.end(), m.mVertices);
  m.mNumVertices = static_cast<unsigned>(kept.size());
  delete[] m.mNormals;
  m.mNormals = nullptr;
  for (unsigned c = 0; c < AI_MAX_NUMBER_OF_TEXTURECOORDS; ++c) {
    delete[] m.mTextureCoords[c];
    m.mTextureCoords[c] = nullptr;
  }
  for (unsigned c = 0; c < AI_MAX_NUMBER_OF_COLOR_SETS; ++c) {
    delete[] m.mColors[c];
    m.mColors[c] = nullptr;
  }
}

/// A mesh file cut to its first `faces` faces per mesh, as Collada text (empty if assimp
/// cannot do it).
std::string cutMesh(const fs::path& mesh, unsigned faces) {
  Assimp::Importer importer;
  const aiScene* read = importer.ReadFile(mesh.string(), 0);
  if (read == nullptr || read->mNumMeshes == 0 || read->mRootNode == nullptr) return {};
  aiScene* scene = importer.GetOrphanedScene();
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) cutTo(*scene->mMeshes[i], faces);
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene, "collada");
  std::string text = blob ? std::string(static_cast<const char*>(blob->data), blob->size) : std::string();
  delete scene;
  return text;
}

void worldSeeds(const fs::path& out, const fs::path& worlds) {
  if (fs::exists(worlds / "small_maze" / "small_maze.world")) {
    seed(out, "small_maze.txt", packWorld(worlds / "small_maze" / "small_maze.world", worlds / "small_maze" / "models", 65536));
  }
  const fs::path mine = worlds / "pittsburgh_mine";
  if (fs::exists(mine / "pittsburgh_mine.world")) {
    std::string text = packWorld(mine / "pittsburgh_mine.world", mine / "models", 4096);  // the .dae is too big
    const std::string cut = cutMesh(mine / "models" / "pittsburgh_mine" / "pittsburgh_mine.dae", 60);
    if (!cut.empty()) text += marker("models/pittsburgh_mine/pittsburgh_mine.dae") + cut + "\n";
    seed(out, "pittsburgh_mine.txt", text);
  }
  const std::string head = "<?xml version='1.0'?>\n<sdf version='1.6'><world name='w'>\n";
  const auto model = [](const std::string& name, const std::string& pose, const std::string& geometry) {
    return "<model name='" + name + "'><static>true</static><pose>" + pose + "</pose><link name='link'><collision name='c'>"
           "<geometry>" + geometry + "</geometry></collision><visual name='v'><geometry>" + geometry +
           "</geometry></visual></link></model>\n";
  };
  seed(out, "primitives.txt",
       head + model("box", "1 2 0.5 0 0 0.3", "<box><size>1 2 1</size></box>") +
           model("cyl", "4 0 1 0 0.2 0", "<cylinder><radius>0.3</radius><length>2</length></cylinder>") +
           model("ball", "0 4 1 0 0 0", "<sphere><radius>0.5</radius></sphere>") +
           model("ground", "0 0 0 0 0 0", "<plane><normal>0 0 1</normal><size>20 20</size></plane>") +
           "<model name='outer'><pose>5 5 0 0 0 1.57</pose><model name='inner'><pose relative_to='__model__'>1 0 0 0 0 0"
           "</pose><link name='l'><pose>0 1 0 0 0 0</pose><collision name='c'><pose>0 0 1 0 0 0</pose><geometry><box>"
           "<size>1 1 1</size></box></geometry></collision></link></model></model>\n<light name='sun' type='directional'/>\n"
           "</world></sdf>\n");
  seed(out, "obj_mesh.txt",
       head + model("rock", "0 0 0 0 0 0", "<mesh><uri>model://rock/rock.obj</uri><scale>2 1 0.5</scale></mesh>") +
           "</world></sdf>\n" + marker("models/rock/rock.obj") +
           "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nf 1 2 3 4\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n");
  seed(out, "stl_mesh.txt",
       head + model("tri", "0 0 1 0 0 0", "<mesh><uri>tri.stl</uri></mesh>") + "</world></sdf>\n" + marker("tri.stl") +
           "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
  seed(out, "include.txt",
       head + "<include><uri>model://wall</uri><pose>1 1 0 0 0 0</pose></include>\n</world></sdf>\n" +
           marker("models/wall/model.config") + "<?xml version='1.0'?><model><name>wall</name><sdf version='1.6'>model.sdf</sdf></model>\n" +
           marker("models/wall/model.sdf") + "<?xml version='1.0'?><sdf version='1.6'>" +
           model("wall", "0 0 1 0 0 0", "<box><size>4 0.2 2</size></box>") + "</sdf>\n");
}

/// A depth frame in `world` from body pose (p, yaw), for `camera`.
real::DepthImage render(const real::sim::World& world, const real::PinholeCamera& camera, const Eigen::Isometry3d& T_WC) {
  real::sim::DepthCameraOptions options;
  options.camera = camera;
  real::sim::DepthCamera cam(world, options);
  return cam.render(T_WC);
}

/// An integrate input: a map over `bounds` and frames rendered in `world` from `views`.
ByteWriter integrateSeed(const real::sim::World& world, const real::Aabb& bounds, double resolution, std::uint8_t flags,
                         const std::vector<Eigen::Isometry3d>& views) {
  ByteWriter w;
  w.range(resolution, 0.1, 0.6);
  w.range(bounds.min.x(), -5.0, 5.0);
  w.range(bounds.min.y(), -5.0, 5.0);
  w.range(bounds.min.z(), -2.0, 2.0);
  w.range(bounds.size().x(), 0.5, 10.0);
  w.range(bounds.size().y(), 0.5, 10.0);
  w.range(bounds.size().z(), 0.5, 4.0);
  w.range(6.0, 0.5, 10.0);
  w.u8(flags);
  const int width = 32, height = 24;
  w.u8(width - 1);
  w.u8(height - 1);
  w.range(1.5708, 0.2, 2.8);
  w.range(1.1781, 0.2, 2.8);
  w.range(6.0, 0.5, 12.0);
  const real::PinholeCamera camera = real::PinholeCamera::fromFov(1.5708, 1.1781, width, height, 6.0);
  for (const Eigen::Isometry3d& T_WC : views) {
    w.u8(0);  // a depth frame
    real::fuzz::writeImage(w, render(world, camera, T_WC));
    real::fuzz::writePose(w, T_WC);
  }
  w.u8(1);  // a cloud of the first frame's points seen from its origin
  real::fuzz::writePoint(w, views.front().translation());
  const std::vector<Vec3> points = real::backProjectDepth(render(world, camera, views.front()), camera, views.front());
  const std::size_t n = std::min<std::size_t>(points.size(), 63);
  w.u8(static_cast<std::uint8_t>(n));
  for (std::size_t i = 0; i < n; ++i) real::fuzz::writePoint(w, points[i * points.size() / n]);
  w.u8(2);  // a take-off ball
  real::fuzz::writePoint(w, views.front().translation());
  w.u8(1);
  w.range(0.8, 0.0, 3.0);
  return w;
}

void integrateSeeds(const fs::path& out, const fs::path& worlds) {
  const real::sim::World maze = real::sim::builtinMaze(1).world;
  std::vector<Eigen::Isometry3d> views;
  for (int k = 0; k < 4; ++k) views.push_back(real::cameraPoseFromBody(Vec3(2, 2, 1), 1.5708 * k));
  const real::Aabb corner{Vec3(0, 0, 0), Vec3(8, 8, 3)};
  seed(out, "builtin_maze_downsampled", integrateSeed(maze, corner, 0.3, 0, views));
  seed(out, "builtin_maze_exact_saved", integrateSeed(maze, corner, 0.2, 1 | 2 | 4, views));
  if (fs::exists(worlds / "small_maze" / "small_maze.world")) {
    const real::sim::World small = real::sim::loadWorld((worlds / "small_maze" / "small_maze.world").string(),
                                                        {(worlds / "small_maze" / "models").string()});
    seed(out, "small_maze", integrateSeed(small, corner, 0.3, 2, views));
  }
}

/// Up to four boxes of `world` (their vertices' bounding boxes) inside `room`, for a toy world.
std::vector<real::test::Box> boxesIn(const real::sim::World& world, const real::Aabb& room) {
  std::vector<real::test::Box> boxes;
  for (const real::sim::Shape& s : world.shapes) {
    if (s.kind != real::sim::Shape::Kind::Box || boxes.size() == 4) continue;
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (std::size_t t = s.first_triangle; t < s.first_triangle + s.triangle_count; ++t) {
      for (int k = 0; k < 3; ++k) {
        lo = lo.cwiseMin(world.vertices[world.triangles[t](k)]);
        hi = hi.cwiseMax(world.vertices[world.triangles[t](k)]);
      }
    }
    lo = lo.cwiseMax(room.min);
    hi = hi.cwiseMin(room.max);
    const Vec3 extent = hi - lo;
    if ((extent.array() >= 0.2).all() && (extent.array() <= 4.0).all()) boxes.push_back(real::test::Box{lo, hi});
  }
  return boxes;
}

/// An explorer input: the session, then `steps` rounds of "plan, fly 0.5 s and look".
ByteWriter explorerSeed(const real::fuzz::ExplorerSession& session, int steps, bool extras) {
  ByteWriter w;
  real::fuzz::writeExplorerSession(w, session);
  w.u8(0);  // look before the first plan
  w.range(0.1, 0.02, 1.0);
  for (int i = 0; i < steps; ++i) {
    w.u8(1);
    for (int k = 0; k < 5; ++k) {
      w.u8(0);
      w.range(0.1, 0.02, 1.0);
    }
    if (extras && i == steps / 2) {
      w.u8(2);  // a plan from a perturbed state: 0.3 m off, moving at 0.5 m/s
      for (double v : {0.3, 0.0, 0.0}) w.range(v, -1.0, 1.0);
      for (double v : {0.5, 0.0, 0.0}) w.range(v, -2.0 * session.options.v_max, 2.0 * session.options.v_max);
      for (int k = 0; k < 3; ++k) w.range(0.0, -10.0, 10.0);
      for (int k = 0; k < 3; ++k) w.range(0.0, -50.0, 50.0);
      w.range(0.0, -7.0, 7.0);
      w.range(0.0, -2.0, 2.0);
      w.u8(6);  // correct node 0 by 0.1 m, carrying the map along
      w.u8(1);
      w.u8(0);
      real::fuzz::writePoint(w, session.start.p_W + Vec3(0.1, 0.0, 0.0));
      w.u8(1);
      w.range(session.start.yaw, -3.2, 3.2);
      w.u8(1);
      real::fuzz::writePoint(w, Vec3(2.0, 0.0, 0.0));  // a 0.1 m shift (x 0.05)
      w.range(0.0, -0.3, 0.3);
      w.u8(5);  // time backwards
      w.range(0.5, 0.001, 1.0);
      w.u8(0);
      w.u8(7);  // sample 30 s ahead
      w.range(30.0, -5.0, 60.0);
    }
  }
  return w;
}

void explorerSeeds(const fs::path& out, const fs::path& worlds) {
  real::fuzz::ExplorerSession room;
  room.options.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(8, 6, 3)};
  room.options.v_max = 1.0;
  room.options.camera = real::PinholeCamera::fromFov(1.5708, 1.1781, 48, 36, 6.0);
  room.options.map.clear_no_return = true;
  room.options.peacock.pitch_samples = 5;
  room.options.peacock.yaw_samples = 7;
  room.options.peacock.second_yaw_samples = 5;
  room.boxes = {real::test::Box{Vec3(3.5, 0, 0), Vec3(4.0, 4.0, 3.0)}};
  room.start.p_W = Vec3(1.5, 1.5, 1.0);
  seed(out, "room_wall", explorerSeed(room, 6, false));
  real::fuzz::ExplorerSession loop = room;
  loop.options.return_home = true;
  loop.options.reanchor.enabled = true;
  loop.options.map.insertion = real::InsertionMode::Exact;
  loop.boxes = {real::test::Box{Vec3(2.5, 2.0, 0), Vec3(5.5, 4.0, 3.0)}};
  loop.start.p_W = Vec3(1.0, 1.0, 1.2);
  seed(out, "room_loop_extras", explorerSeed(loop, 6, true));
  const real::Aabb corner{Vec3(0, 0, 0), Vec3(12, 12, 3)};
  real::fuzz::ExplorerSession maze = room;
  maze.options.bounds = corner;
  maze.boxes = boxesIn(real::sim::builtinMaze(1).world, corner);
  maze.start.p_W = Vec3(2, 2, 1);
  seed(out, "builtin_maze_corner", explorerSeed(maze, 6, true));
  if (fs::exists(worlds / "small_maze" / "small_maze.world")) {
    maze.boxes = boxesIn(real::sim::loadWorld((worlds / "small_maze" / "small_maze.world").string(),
                                              {(worlds / "small_maze" / "models").string()}),
                         corner);
    seed(out, "small_maze_corner", explorerSeed(maze, 6, false));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: real_fuzz_seeds OUT SHARED_WORLDS_DIR SOURCE_DIR\n";
    return 2;
  }
  const fs::path out = argv[1], worlds = argv[2], source = argv[3];
  if (!fs::is_directory(worlds)) std::cerr << "real_fuzz_seeds: " << worlds << " is absent: no seeds from shared worlds\n";
  try {
    optionsSeeds(out / "options_yaml", source);
    scenarioSeeds(out / "scenario", worlds);
    worldSeeds(out / "world", worlds);
    integrateSeeds(out / "integrate", worlds);
    explorerSeeds(out / "explorer", worlds);
  } catch (const std::exception& e) {
    std::cerr << "real_fuzz_seeds: " << e.what() << '\n';
    return 1;
  }
  std::cout << "real_fuzz_seeds: " << written << " seeds in " << out.string() << '\n';
  return 0;
}
