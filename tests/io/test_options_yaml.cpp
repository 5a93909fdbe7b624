#include <catch2/catch.hpp>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <real/io/options_yaml.hpp>

using real::Vec3;

namespace {
real::ExplorerOptions base() {
  real::ExplorerOptions o;
  o.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)};
  return o;
}
}  // namespace

TEST_CASE("Options survive a YAML round trip field by field", "[io]") {
  real::ExplorerOptions o = base();
  o.v_max = 2.5;
  o.loop_closing = false;
  o.startup.free_radius = 0.55;
  o.local.gamma = 3.0;
  o.global.zeta = 0.25;
  o.loop.kappa_slope = 0.3;
  o.peacock.yaw_samples = 9;
  o.peacock.max_speed_ratio = 1.05;
  o.map.insertion = real::InsertionMode::Exact;
  o.global.sight_point_nodes = 4;
  o.global.choice = real::TargetChoice::Tour;
  o.global.tour_sites = 5;
  o.global.keep_margin = 1.5;
  o.flight.speed_factor = 1.25;
  o.flight.refinement.max_repair_iterations = 3;
  o.flight.turn_before_departure = false;
  o.abort_back_min_cells = 7;
  o.camera = real::PinholeCamera::fromFov(1.2, 0.9, 200, 150, 6.0);
  const std::string text = real::dumpExplorerOptions(o);
  const real::ExplorerOptions back = real::parseExplorerOptions(text);
  CHECK(back.bounds.max.isApprox(Vec3(24, 28, 3)));
  CHECK(back.v_max == 2.5);
  CHECK_FALSE(back.loop_closing);
  REQUIRE(back.startup.free_radius.has_value());
  CHECK(*back.startup.free_radius == Approx(0.55));
  CHECK(back.local.gamma == 3.0);
  CHECK(back.global.zeta == 0.25);
  CHECK(back.loop.kappa_slope == 0.3);
  CHECK(back.peacock.yaw_samples == 9);
  CHECK(back.peacock.max_speed_ratio == 1.05);
  CHECK(back.map.insertion == real::InsertionMode::Exact);
  CHECK(back.global.sight_point_nodes == 4);
  CHECK(back.global.choice == real::TargetChoice::Tour);
  CHECK(back.global.tour_sites == 5);
  CHECK(back.global.keep_margin == 1.5);
  CHECK(back.flight.speed_factor == 1.25);
  CHECK(back.flight.refinement.max_repair_iterations == 3);
  CHECK_FALSE(back.flight.turn_before_departure);
  CHECK(back.abort_back_min_cells == 7);
  CHECK(back.camera.width == 200);
  CHECK(back.camera.horizontalFov() == Approx(1.2));
  // Dumping again gives the same document: nothing is lost or added on the way.
  CHECK(real::dumpExplorerOptions(back) == text);
}

TEST_CASE("Absent keys keep their defaults", "[io]") {
  const real::ExplorerOptions o = real::parseExplorerOptions("v_max: 0.75\n", base());
  CHECK(o.v_max == 0.75);
  CHECK(o.yaw_rate_max == base().yaw_rate_max);
  CHECK(o.bounds.max.isApprox(base().bounds.max));
}

TEST_CASE("Bad option documents give errors naming the key", "[io]") {
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_mx: 1.0\n", base()), Catch::Contains("unknown options key 'v_mx'"));
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("local:\n  gama: 1\n", base()),
                      Catch::Contains("'local.gama'"));
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_max: fast\n", base()), Catch::Contains("'v_max'"));
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("bounds:\n  min: [0, 0]\n", base()),
                      Catch::Contains("'bounds.min' must be a list of 3 numbers"));
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_max: -1\n", base()), Catch::Contains("v_max"));
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("map:\n  insertion: fast\n", base()),
                      Catch::Contains("'map.insertion' must be 'downsampled' or 'exact', got 'fast'"));
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("global:\n  choice: greedy\n", base()),
                      Catch::Contains("'global.choice' must be 'gain', 'tour' or 'gain-then-tour', got 'greedy'"));
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("global:\n  tour_sites: 13\n", base()),
                      Catch::Contains("GlobalPlannerOptions.tour_sites must be in [1, 12], got 13"));
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_max: [1\n", base()), Catch::Contains("malformed"));
  REQUIRE_THROWS_WITH(real::loadExplorerOptions("/nonexistent/options.yaml", base()),
                      Catch::Contains("cannot read options file '/nonexistent/options.yaml'"));
}

TEST_CASE("A key written twice is an error naming it and both lines", "[io]") {
  // yaml-cpp keeps both entries and a lookup returns the first: the edited second one would be
  // silently ignored.
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_max: 1.0\nyaw_rate_max: 0.8\nv_max: 2.0\n", base()),
                      "options YAML: key 'v_max' appears twice (lines 1 and 3); keep one");
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("peacock:\n  yaw_samples: 5\n  yaw_samples: 9\n", base()),
                      Catch::Contains("key 'peacock.yaw_samples' appears twice (lines 2 and 3)"));
  // Quoting does not make it another key.
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_max: 1.0\n\"v_max\": 2.0\n", base()),
                      Catch::Contains("key 'v_max' appears twice"));
  // The same name in two sections is two keys.
  CHECK_NOTHROW(real::parseExplorerOptions("escape:\n  speed: 0.4\nlocal:\n  gamma: 2\n", base()));
}

TEST_CASE("A second YAML document in the file is an error, not silently dropped", "[io]") {
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_max: 1.0\n---\nv_max: 2.0\n", base()),
                      "options YAML: holds 2 YAML documents (separated by --- at line 2); it must be one");
  CHECK(real::parseExplorerOptions("---\nv_max: 1.0\n", base()).v_max == 1.0);  // one document, marked
  CHECK(real::parseExplorerOptions("", base()).v_max == base().v_max);          // none: the defaults
  // yaml-cpp 0.7 reads endless empty documents from these 64 bytes (found by fuzzing: reading
  // them all took gigabytes); they are counted up to 16 and refused.
  const std::string endless("# A plan/A:\n  lambdstartup:\n , freedra: -1aZ_iu\ns: ~\np\x9b\x9e" "coctartu", 64);
  REQUIRE_THROWS_WITH(real::parseExplorerOptions(endless, base()), Catch::Contains("holds 16 or more YAML documents"));
}

TEST_CASE("A key that is not a plain name is an error naming its line, not an internal one", "[io]") {
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("? [1, 2]\n: 3\n", base()),
                      "options YAML: a key at line 1 is a list; keys must be plain names");
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("local:\n  {a: 1}: 3\n", base()),
                      "options YAML: a key inside 'local' at line 2 is a mapping; keys must be plain names");
}

TEST_CASE("Deep or self-referring documents are refused before they cost stack or memory", "[io]") {
  std::string deep;
  for (int i = 0; i < 3000; ++i) deep += "a: {";
  deep += std::string(3000, '}');
  REQUIRE_THROWS_WITH(real::parseExplorerOptions(deep, base()), Catch::StartsWith("options YAML: nests deeper than"));
  std::string nested;  // within yaml-cpp's own limit, beyond ours
  for (int i = 0; i < 40; ++i) nested += "a: {";
  nested += "b: 1" + std::string(40, '}');
  REQUIRE_THROWS_WITH(real::parseExplorerOptions(nested, base()), Catch::Contains("nests deeper than 16 levels"));
  // A mapping that contains itself through an alias (crashed with a stack overflow).
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("a: &x {b: *x}\n", base()),
                      Catch::Contains("an alias refers to a mapping that contains it"));
  // Aliases that double at every level (2^20 leaves).
  std::string bomb = "l0: &l0 {x: 1, y: 1}\n";
  for (int i = 1; i <= 20; ++i) {
    bomb += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " {p: *l" + std::to_string(i - 1) + ", q: *l" +
            std::to_string(i - 1) + "}\n";
  }
  REQUIRE_THROWS_WITH(real::parseExplorerOptions(bomb, base()), Catch::Contains("more than 100000 YAML nodes"));
}

TEST_CASE("A value of the wrong type names the key, the value and the type expected", "[io]") {
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("peacock:\n  yaw_samples: 7.5\n", base()),
                      "options key 'peacock.yaw_samples' must be an integer (32-bit), got '7.5'");
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("min_cluster_size: 99999999999\n", base()),
                      "options key 'min_cluster_size' must be an integer (32-bit), got '99999999999'");
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("loop_closing: maybe\n", base()),
                      "options key 'loop_closing' must be true or false, got 'maybe'");
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_max: [1, 2]\n", base()),
                      "options key 'v_max' must be a number, got a list");
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("v_max:\n", base()), "options key 'v_max' must be a number, got nothing");
  REQUIRE_THROWS_WITH(real::parseExplorerOptions("bounds:\n  max: [1, fast, 3]\n", base()),
                      "options key 'bounds.max[1]' must be a number, got 'fast'");
}

TEST_CASE("A NaN or infinite option is rejected naming its key", "[io]") {
  for (const char* value : {".nan", ".inf", "-.inf", ".NaN", ".Inf"}) {
    INFO(value);
    REQUIRE_THROWS_WITH(real::parseExplorerOptions(std::string("peacock:\n  yaw_spread: ") + value + "\n", base()),
                        std::string("options key 'peacock.yaw_spread' must be a finite number, got '") + value + "'");
    REQUIRE_THROWS_WITH(real::parseExplorerOptions(std::string("flight:\n  speed_factor: ") + value + "\n", base()),
                        Catch::StartsWith("options key 'flight.speed_factor' must be a finite number"));
    REQUIRE_THROWS_WITH(real::parseExplorerOptions(std::string("bounds:\n  max: [1, ") + value + ", 3]\n", base()),
                        Catch::StartsWith("options key 'bounds.max[1]' must be a finite number"));
  }
  // Every numeric key of the document, not only those: dump the defaults, poison each in turn.
  const std::string text = real::dumpExplorerOptions(base());
  std::istringstream lines(text);
  std::string line;
  std::vector<std::string> all(1);
  while (std::getline(lines, line)) all.push_back(line);
  int poisoned = 0;
  for (std::size_t i = 1; i < all.size(); ++i) {
    const std::size_t colon = all[i].find(": ");
    if (colon == std::string::npos) continue;
    const std::string value = all[i].substr(colon + 2);
    char* end = nullptr;
    std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0') continue;  // numbers only (an integer key says "must be an integer")
    std::string doc;
    for (std::size_t k = 1; k < all.size(); ++k) doc += (k == i ? all[k].substr(0, colon + 2) + ".nan" : all[k]) + "\n";
    INFO(all[i]);
    REQUIRE_THROWS_WITH(real::parseExplorerOptions(doc, base()), Catch::Contains("got '.nan'"));
    ++poisoned;
  }
  CHECK(poisoned >= 55);  // the document holds 58 numbers; a scan that found none would prove nothing
}

TEST_CASE("peacock.yaw_spread sets the first-step fan the Explorer flies", "[io]") {
  // It used to land in a field that ExplorerOptions::resolved() overwrites: accepted, no effect.
  const real::ExplorerOptions narrow = real::parseExplorerOptions("peacock:\n  yaw_spread: 0.1\n", base());
  REQUIRE(narrow.peacock_yaw_spread.has_value());
  CHECK(*narrow.peacock_yaw_spread == 0.1);
  CHECK(narrow.resolved().peacock.yaw_spread == 0.1);
  // Unset (the default) dumps as null and reads back unset: the widest fan within yaw_rate_max.
  const std::string text = real::dumpExplorerOptions(base());
  CHECK(text.find("yaw_spread: ~") != std::string::npos);
  CHECK_FALSE(real::parseExplorerOptions(text, base()).peacock_yaw_spread.has_value());
  CHECK(real::parseExplorerOptions(real::dumpExplorerOptions(narrow), base()).peacock_yaw_spread == 0.1);
}

TEST_CASE("A camera's field of view reads back to the same document, whatever its digits", "[io]") {
  // The fuzzer's finding (fuzz/regressions/options_yaml/camera-fov-round-trip): a camera
  // dumped, read and dumped again came back with a vertical field of view one unit off in its
  // 17th digit (tan and atan do not invert exactly). Many random cameras, each dumped twice.
  std::srand(5);
  const auto uniform = [](double lo, double hi) { return lo + (hi - lo) * (std::rand() / double(RAND_MAX)); };
  int checked = 0;
  for (int k = 0; k < 400; ++k) {
    real::ExplorerOptions o = base();
    const int w = 1 + std::rand() % 2000, h = 1 + std::rand() % 2000;
    const double hf = uniform(1.0, 179.0), vf = uniform(1.0, 179.0);
    std::ostringstream doc;
    doc.precision(17);
    doc << "camera:\n  width: " << w << "\n  height: " << h << "\n  h_fov_deg: " << hf << "\n  v_fov_deg: " << vf << "\n";
    real::ExplorerOptions first;
    try {
      first = real::parseExplorerOptions(doc.str(), o);
    } catch (const real::Error&) {
      continue;  // a camera validate() refuses (too few pixels for its angles)
    }
    ++checked;
    const std::string text = real::dumpExplorerOptions(first);
    const real::ExplorerOptions back = real::parseExplorerOptions(text, o);
    INFO(doc.str());
    REQUIRE(real::dumpExplorerOptions(back) == text);
    CHECK(back.camera.horizontalFov() == Approx(hf * 3.14159265358979323846 / 180.0).epsilon(1e-11));
    CHECK(back.camera.verticalFov() == Approx(vf * 3.14159265358979323846 / 180.0).epsilon(1e-11));
  }
  CHECK(checked > 300);
}
