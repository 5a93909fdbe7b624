#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include <real/sim/world_loader.hpp>

#include "shared_worlds.hpp"

namespace fs = std::filesystem;
using real::Vec3;
using real::sim::Shape;

namespace {

const fs::path kWorlds = real::sim::test::sharedWorlds();

bool haveSmallMaze() { return real::sim::test::haveWorld("small_maze", {"small_maze.world", "models"}); }
bool havePittsburghMine() {
  return real::sim::test::haveWorld("pittsburgh_mine",
                                    {"pittsburgh_mine.world", "models/pittsburgh_mine/pittsburgh_mine.dae"});
}

/// A fresh temporary folder for files written by a test.
fs::path tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("real_sim_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void writeFile(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string worldWith(const std::string& body) {
  return "<?xml version='1.0'?><sdf version='1.6'><world name='w'>" + body + "</world></sdf>";
}

std::string staticModel(const std::string& name, const std::string& pose, const std::string& geometry) {
  return "<model name='" + name + "'><static>true</static><pose>" + pose +
         "</pose><link name='link'><collision name='c'><geometry>" + geometry +
         "</geometry></collision></link></model>";
}

const Shape& shapeNamed(const real::sim::World& world, const std::string& name) {
  for (const Shape& s : world.shapes) {
    if (s.name == name) return s;
  }
  FAIL("no shape " << name);
  return world.shapes.front();
}

}  // namespace

TEST_CASE("small_maze loads to the ground box and 37 walls with composed poses", "[sim][world]") {
  if (!haveSmallMaze()) return;
  const real::sim::World world =
      real::sim::loadWorld((kWorlds / "small_maze" / "small_maze.world").string(), {(kWorlds / "small_maze" / "models").string()});
  REQUIRE(world.shapes.size() == 38);
  for (const Shape& s : world.shapes) CHECK(s.kind == Shape::Kind::Box);
  CHECK(world.triangles.size() == 38 * 12);

  // w1: include pose (0, 4, 0, yaw 1.5708) composed with the wall link pose (0, 0, 2.5).
  const Shape& w1 = shapeNamed(world, "smaze2d::w1::link::collision");
  CHECK(w1.T_WS.translation().isApprox(Vec3(0, 4, 2.5), 1e-9));
  CHECK(w1.size.isApprox(Vec3(8, 0.4, 5)));
  const Vec3 x_axis = w1.T_WS.linear().col(0);
  CHECK(std::atan2(x_axis.y(), x_axis.x()) == Approx(1.5708).margin(1e-9));
  CHECK(x_axis.z() == Approx(0.0).margin(1e-12));

  // The wall's triangles span exactly its rotated box: x 0 +- 0.2, y 4 +- 4, z 0..5
  // (1e-4: yaw 1.5708 is pi/2 to 4e-6, times 4 m).
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (std::size_t t = w1.first_triangle; t < w1.first_triangle + w1.triangle_count; ++t) {
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(world.vertices[world.triangles[t](k)]);
      hi = hi.cwiseMax(world.vertices[world.triangles[t](k)]);
    }
  }
  CHECK((lo - Vec3(-0.2, 0, 0)).norm() < 1e-4);
  CHECK((hi - Vec3(0.2, 8, 5)).norm() < 1e-4);

  // The light of sun_2 and the world plugin are ignored, and said so.
  auto mentions = [&](const std::string& what) {
    for (const std::string& w : world.warnings) {
      if (w.find(what) != std::string::npos) return true;
    }
    return false;
  };
  CHECK(mentions("plugin 'default::ros_interface_plugin'"));
  CHECK(mentions("light"));
}

TEST_CASE("pittsburgh_mine loads its Collada mesh Z-up at the model pose", "[sim][world]") {
  if (!havePittsburghMine()) return;
  const fs::path dir = kWorlds / "pittsburgh_mine";
  const real::sim::World world = real::sim::loadWorld((dir / "pittsburgh_mine.world").string(), {(dir / "models").string()});
  REQUIRE(world.shapes.size() == 1);
  CHECK(world.shapes[0].kind == Shape::Kind::Mesh);
  CHECK(world.triangles.size() == 13834);
  const real::Aabb box = world.boundingBox();
  // README: mesh x 0..252.3, y -327.2..0, z 0..2.75, placed at (-22, 92.5, 0); 0.05 m covers
  // the README's one-decimal rounding.
  CHECK(box.min.x() == Approx(-22.0).margin(0.05));
  CHECK(box.max.x() == Approx(230.3).margin(0.05));
  CHECK(box.min.y() == Approx(-234.7).margin(0.05));
  CHECK(box.max.y() == Approx(92.5).margin(0.05));
  CHECK(box.min.z() == Approx(0.0).margin(0.05));
  CHECK(box.max.z() == Approx(2.75).margin(0.05));
}

TEST_CASE("loadWorld triangulates primitives and scaled meshes at composed nested poses", "[sim][world]") {
  const fs::path dir = tempDir("primitives");
  // A tetrahedron as OBJ and as ASCII STL, placed with <scale>.
  writeFile(dir / "models" / "tet" / "tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  writeFile(dir / "tet.stl",
            "solid t\n facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0 1 0\n   vertex 1 0 0\n"
            "  endloop\n endfacet\n facet normal 0 -1 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
            "   vertex 0 0 1\n  endloop\n endfacet\nendsolid t\n");
  const std::string nested =
      "<model name='a'><static>true</static><pose>1 0 0 0 0 1.5707963267948966</pose>"
      "<model name='b'><pose>1 0 0 0 0 0</pose><link name='l'><pose>0 0 1 0 0 0</pose>"
      "<collision name='c'><pose>0 1 0 0 0 0</pose><geometry><box><size>1 2 3</size></box></geometry></collision>"
      "<visual name='v'><geometry><box><size>1 2 3</size></box></geometry></visual></link></model></model>";
  writeFile(dir / "w.world",
            worldWith(nested + staticModel("cyl", "0 0 5 0 0 0", "<cylinder><radius>0.5</radius><length>2</length></cylinder>") +
                      staticModel("ball", "0 0 -5 0 0 0", "<sphere><radius>0.7</radius></sphere>") +
                      staticModel("ground", "0 0 -10 0 0 0", "<plane><normal>0 0 1</normal><size>10 20</size></plane>") +
                      staticModel("obj", "10 0 0 0 0 0", "<mesh><uri>model://tet/tet.obj</uri><scale>2 3 4</scale></mesh>") +
                      staticModel("stl", "20 0 0 0 0 0", "<mesh><uri>tet.stl</uri></mesh>") +
                      "<model name='ghost'><static>true</static><link name='l'><visual name='v'><geometry><box><size>1 1 1</size>"
                      "</box></geometry></visual></link></model>"));
  const real::sim::World world = real::sim::loadWorld((dir / "w.world").string(), {(dir / "models").string()});
  REQUIRE(world.shapes.size() == 6);

  auto bounds = [&](const std::string& name) {
    const Shape& s = shapeNamed(world, name);
    real::Aabb b{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
    for (std::size_t t = s.first_triangle; t < s.first_triangle + s.triangle_count; ++t) {
      for (int k = 0; k < 3; ++k) {
        b.min = b.min.cwiseMin(world.vertices[world.triangles[t](k)]);
        b.max = b.max.cwiseMax(world.vertices[world.triangles[t](k)]);
      }
    }
    return b;
  };
  auto near = [](const Vec3& a, const Vec3& b) { return (a - b).norm() < 1e-9; };

  // Nested: a = (1,0,0) yawed 90 deg; b at (1,0,0) in a; link (0,0,1) in b; collision (0,1,0)
  // in the link. In the world: (1,0,0) + R(90)(1,0,0) + (0,0,1) + R(90)(0,1,0) = (1,1,1) + (-1,0,0).
  const Shape& box = shapeNamed(world, "a::b::l::c");
  CHECK(near(box.T_WS.translation(), Vec3(0, 1, 1)));
  const real::Aabb bb = bounds("a::b::l::c");  // x and y swap under the 90 deg yaw
  CHECK(near(bb.min, Vec3(-1, 0.5, -0.5)));
  CHECK(near(bb.max, Vec3(1, 1.5, 2.5)));

  const real::Aabb cyl = bounds("cyl::link::c");  // vertices on the circle: x spans exactly 2 r
  CHECK(cyl.min.x() == Approx(-0.5));
  CHECK(cyl.max.x() == Approx(0.5));
  CHECK(cyl.min.z() == Approx(4.0));
  CHECK(cyl.max.z() == Approx(6.0));
  for (std::size_t t = shapeNamed(world, "ball::link::c").first_triangle, n = t + shapeNamed(world, "ball::link::c").triangle_count; t < n; ++t) {
    for (int k = 0; k < 3; ++k) REQUIRE((world.vertices[world.triangles[t](k)] - Vec3(0, 0, -5)).norm() == Approx(0.7));
  }
  const real::Aabb plane = bounds("ground::link::c");
  CHECK(near(plane.min, Vec3(-5, -10, -10)));
  CHECK(near(plane.max, Vec3(5, 10, -10)));
  const real::Aabb obj = bounds("obj::link::c");  // unit tetrahedron scaled (2, 3, 4)
  CHECK(shapeNamed(world, "obj::link::c").triangle_count == 4);
  CHECK(near(obj.min, Vec3(10, 0, 0)));
  CHECK(near(obj.max, Vec3(12, 3, 4)));
  const real::Aabb stl = bounds("stl::link::c");  // relative path, resolved next to the world
  CHECK(shapeNamed(world, "stl::link::c").triangle_count == 2);
  CHECK(near(stl.min, Vec3(20, 0, 0)));
  CHECK(near(stl.max, Vec3(21, 1, 1)));

  bool ghost_warned = false;
  for (const std::string& w : world.warnings) ghost_warned |= w.find("'ghost::l' has visuals but no collision") != std::string::npos;
  CHECK(ghost_warned);
}

TEST_CASE("loadWorld rejects broken worlds with a message naming the file and element", "[sim][world]") {
  const fs::path dir = tempDir("broken");
  const std::vector<std::string> models{(dir / "models").string()};
  fs::create_directories(dir / "models");
  auto load = [&](const std::string& file) { return real::sim::loadWorld((dir / file).string(), models); };

  REQUIRE_THROWS_WITH(load("absent.world"), Catch::Contains("absent.world' does not exist"));
  writeFile(dir / "x.world", worldWith(staticModel("m", "0 0 0 0 0 0", "<box><size>1 1 1</size></box>")));
  REQUIRE_THROWS_WITH(real::sim::loadWorld((dir / "x.world").string(), {(dir / "nowhere").string()}),
                      Catch::Contains("model path '" + (dir / "nowhere").string() + "' is not a directory"));

  writeFile(dir / "garbage.world", "<sdf version='1.6'><world name='w'><model name='m'>");
  REQUIRE_THROWS_WITH(load("garbage.world"), Catch::Contains("garbage.world") && Catch::Contains("Error parsing XML"));

  writeFile(dir / "include.world", worldWith("<include><uri>model://no_such_model</uri></include>"));
  REQUIRE_THROWS_WITH(load("include.world"), Catch::Contains("include.world") && Catch::Contains("no_such_model"));

  writeFile(dir / "heightmap.world",
            worldWith(staticModel("hill", "0 0 0 0 0 0", "<heightmap><uri>h.png</uri><size>1 1 1</size></heightmap>")));
  REQUIRE_THROWS_WITH(load("heightmap.world"), Catch::Contains("heightmap.world") &&
                                                   Catch::Contains("collision 'hill::link::c' has unsupported geometry <heightmap>"));

  writeFile(dir / "mesh.world", worldWith(staticModel("rock", "0 0 0 0 0 0", "<mesh><uri>model://rock/rock.dae</uri></mesh>")));
  REQUIRE_THROWS_WITH(load("mesh.world"), Catch::Contains("mesh.world") && Catch::Contains("collision 'rock::link::c'") &&
                                              Catch::Contains("mesh 'model://rock/rock.dae' not found"));

  writeFile(dir / "models" / "bad" / "bad.obj", "this is not a mesh\n");
  writeFile(dir / "badmesh.world", worldWith(staticModel("bad", "0 0 0 0 0 0", "<mesh><uri>model://bad/bad.obj</uri></mesh>")));
  REQUIRE_THROWS_WITH(load("badmesh.world"), Catch::Contains("bad.obj") && Catch::Contains("collision 'bad::link::c'"));

  writeFile(dir / "empty.world", worldWith(""));
  REQUIRE_THROWS_WITH(load("empty.world"), Catch::Contains("empty.world' has no collision geometry"));

  writeFile(dir / "model_only.sdf", "<?xml version='1.0'?><sdf version='1.6'>" +
                                        staticModel("m", "0 0 0 0 0 0", "<box><size>1 1 1</size></box>") + "</sdf>");
  REQUIRE_THROWS_WITH(load("model_only.sdf"), Catch::Contains("model_only.sdf' has no <world> element"));
}

namespace {

/// A binary STL of `n` copies of one triangle (84 + 50 n bytes).
void writeBinaryStl(const fs::path& file, std::uint32_t n) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  const char header[80] = {};
  out.write(header, sizeof header);
  const unsigned char count[4] = {static_cast<unsigned char>(n), static_cast<unsigned char>(n >> 8),
                                  static_cast<unsigned char>(n >> 16), static_cast<unsigned char>(n >> 24)};
  out.write(reinterpret_cast<const char*>(count), 4);
  const float facet[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};  // normal, then three corners
  for (std::uint32_t i = 0; i < n; ++i) {
    out.write(reinterpret_cast<const char*>(facet), sizeof facet);
    out.write("\0\0", 2);
  }
}

}  // namespace

TEST_CASE("loadWorld refuses a world of more triangles than the limit before building it", "[sim][world]") {
  const fs::path dir = tempDir("limits");
  real::sim::SimulationLimits limits;
  limits.max_triangles = 100;

  // A binary STL is refused from its header: 101 triangles against 100.
  writeBinaryStl(dir / "big.stl", 101);
  writeFile(dir / "stl.world", worldWith(staticModel("floor", "0 0 0 0 0 0", "<mesh><uri>big.stl</uri></mesh>")));
  REQUIRE_THROWS_WITH(real::sim::loadWorld((dir / "stl.world").string(), {}, limits),
                      Catch::Contains("collision 'floor::link::c'") && Catch::Contains("(101 triangles)") &&
                          Catch::Contains("brings the world to 101 triangles") &&
                          Catch::Contains("more than SimulationLimits.max_triangles = 100"));
  // At the limit it loads.
  writeBinaryStl(dir / "ok.stl", 100);
  writeFile(dir / "ok.world", worldWith(staticModel("floor", "0 0 0 0 0 0", "<mesh><uri>ok.stl</uri></mesh>")));
  CHECK(real::sim::loadWorld((dir / "ok.world").string(), {}, limits).triangles.size() == 100);

  // Another format is counted before post-processing: an OBJ of 60 quads is 120 triangles.
  std::string obj;
  for (int i = 0; i < 60; ++i) {
    obj += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i) + " 1 0\nv " + std::to_string(i) + " 1 1\nv " +
           std::to_string(i) + " 0 1\n";
  }
  for (int i = 0; i < 60; ++i) {
    obj += "f " + std::to_string(4 * i + 1) + " " + std::to_string(4 * i + 2) + " " + std::to_string(4 * i + 3) + " " +
           std::to_string(4 * i + 4) + "\n";
  }
  writeFile(dir / "quads.obj", obj);
  writeFile(dir / "obj.world", worldWith(staticModel("q", "0 0 0 0 0 0", "<mesh><uri>quads.obj</uri></mesh>")));
  REQUIRE_THROWS_WITH(real::sim::loadWorld((dir / "obj.world").string(), {}, limits),
                      Catch::Contains("quads.obj") && Catch::Contains("(120 triangles)"));

  // Each use of a mesh counts: two uses of the 100-triangle STL are 200.
  writeFile(dir / "twice.world", worldWith(staticModel("a", "0 0 0 0 0 0", "<mesh><uri>ok.stl</uri></mesh>") +
                                           staticModel("b", "5 0 0 0 0 0", "<mesh><uri>ok.stl</uri></mesh>")));
  REQUIRE_THROWS_WITH(real::sim::loadWorld((dir / "twice.world").string(), {}, limits),
                      Catch::Contains("collision 'b::link::c'") && Catch::Contains("brings the world to 200 triangles"));

  // Primitives count too: nine boxes are 108 triangles.
  std::string boxes;
  for (int i = 0; i < 9; ++i) {
    boxes += staticModel("box" + std::to_string(i), std::to_string(2 * i) + " 0 0 0 0 0", "<box><size>1 1 1</size></box>");
  }
  writeFile(dir / "boxes.world", worldWith(boxes));
  REQUIRE_THROWS_WITH(real::sim::loadWorld((dir / "boxes.world").string(), {}, limits),
                      Catch::Contains("collision 'box8::link::c'") && Catch::Contains("brings the world to 108 triangles"));
  CHECK(real::sim::loadWorld((dir / "boxes.world").string()).triangles.size() == 108);  // the default limit takes it

  limits.max_triangles = 0;
  REQUIRE_THROWS_WITH(real::sim::loadWorld((dir / "ok.world").string(), {}, limits),
                      "SimulationLimits.max_triangles must be >= 1, got 0");
}

namespace {

/// One triangle as Collada, its index list `p` (a valid one is "0 1 2") and the attributes of
/// its <float_array> after the id.
std::string colladaTriangle(const std::string& p, const std::string& array_attributes = " count=\"9\"") {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
         "  <asset><unit meter=\"1\"/><up_axis>Z_UP</up_axis></asset>\n"
         "  <library_geometries><geometry id=\"g\"><mesh>\n"
         "    <source id=\"g-pos\"><float_array id=\"g-pos-a\"" + array_attributes + ">0 0 0 1 0 0 0 1 0</float_array>\n"
         "      <technique_common><accessor source=\"#g-pos-a\" count=\"3\" stride=\"3\">\n"
         "        <param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/>\n"
         "      </accessor></technique_common></source>\n"
         "    <vertices id=\"g-v\"><input semantic=\"POSITION\" source=\"#g-pos\"/></vertices>\n"
         "    <triangles count=\"1\"><input semantic=\"VERTEX\" source=\"#g-v\" offset=\"0\"/>\n"
         "      <p>" + p + "</p></triangles>\n"
         "  </mesh></geometry></library_geometries>\n"
         "  <library_visual_scenes><visual_scene id=\"s\"><node id=\"n\"><instance_geometry url=\"#g\"/></node></visual_scene></library_visual_scenes>\n"
         "  <scene><instance_visual_scene url=\"#s\"/></scene>\n"
         "</COLLADA>\n";
}

}  // namespace

TEST_CASE("A Collada mesh whose number lists hold a stray character is refused before assimp reads it",
          "[sim][world]") {
  // assimp misreads such a list and allocated 3 GB for a 12 kB file (found by fuzzing).
  const fs::path dir = tempDir("collada_lists");
  const std::vector<std::string> models{(dir / "models").string()};
  writeFile(dir / "models" / "tri" / "good.dae", colladaTriangle("0 1 2"));
  writeFile(dir / "models" / "tri" / "bad.dae", colladaTriangle("0 1[2"));
  writeFile(dir / "good.world", worldWith(staticModel("t", "0 0 0 0 0 0", "<mesh><uri>model://tri/good.dae</uri></mesh>")));
  writeFile(dir / "bad.world", worldWith(staticModel("t", "0 0 0 0 0 0", "<mesh><uri>model://tri/bad.dae</uri></mesh>")));
  const real::sim::World good = real::sim::loadWorld((dir / "good.world").string(), models);
  CHECK(good.triangles.size() == 1);  // the check passes a well-formed file
  REQUIRE_THROWS_WITH(real::sim::loadWorld((dir / "bad.world").string(), models),
                      Catch::Contains("bad.dae") && Catch::Contains("the Collada <p> list at line 11 holds '['"));
}

TEST_CASE("A Collada array without its count attribute is refused before assimp reads it", "[sim][world]") {
  // assimp 5.2 read address 0 for a <float_array> whose count attribute a fuzzer had renamed
  // "ncout" (fuzz/regressions/world/collada-array-without-count).
  const fs::path dir = tempDir("collada_count");
  const std::vector<std::string> models{(dir / "models").string()};
  const auto load = [&](const std::string& attributes) {
    writeFile(dir / "models" / "tri" / "t.dae", colladaTriangle("0 1 2", attributes));
    writeFile(dir / "t.world", worldWith(staticModel("t", "0 0 0 0 0 0", "<mesh><uri>model://tri/t.dae</uri></mesh>")));
    return real::sim::loadWorld((dir / "t.world").string(), models);
  };
  CHECK(load(" count=\"9\"").triangles.size() == 1);
  CHECK(load(" count = '9' name=\"a\"").triangles.size() == 1);  // spaces and either quote are XML
  for (const std::string bad : {"", " ncout=\"9\"", " count=\"\"", " count=\"-9\"", " account=\"9\""}) {
    INFO("attributes after the id: '" << bad << "'");
    REQUIRE_THROWS_WITH(load(bad), Catch::Contains("t.dae") &&
                                       Catch::Contains("the Collada <float_array> at line 5 has no count attribute"));
  }
}

TEST_CASE("A model.config whose sdf version is no version is refused, not a std::terminate", "[sim][world]") {
  // libsdformat 12 hands the string to ignition-math, whose exception on "1.x" ended the
  // process (found by fuzzing).
  const fs::path dir = tempDir("model_config_version");
  const std::vector<std::string> models{(dir / "models").string()};
  const std::string model_sdf = "<?xml version='1.0'?><sdf version='1.6'>" +
                                staticModel("wall", "0 0 1 0 0 0", "<box><size>4 0.2 2</size></box>") + "</sdf>";
  writeFile(dir / "models" / "wall" / "model.sdf", model_sdf);
  writeFile(dir / "w.world", worldWith("<include><uri>model://wall</uri></include>"));
  writeFile(dir / "models" / "wall" / "model.config",
            "<?xml version='1.0'?><model><name>wall</name><sdf version='1.6'>model.sdf</sdf></model>");
  CHECK(real::sim::loadWorld((dir / "w.world").string(), models).triangles.size() == 12);
  writeFile(dir / "models" / "wall" / "model.config",
            "<?xml version='1.0'?><model><name>wall</name><sdf version='1.x'>model.sdf</sdf></model>");
  REQUIRE_THROWS_WITH(real::sim::loadWorld((dir / "w.world").string(), models),
                      Catch::Contains("model.config") && Catch::Contains("<sdf version='1.x'> is not a version"));
}
