#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include <real/baselines/options_yaml.hpp>

using real::Vec3;

namespace {
real::BaselineVehicle vehicle() {
  real::BaselineVehicle v;
  v.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)};
  return v;
}
real::NbvpOptions nbvp() {
  real::NbvpOptions o;
  o.vehicle = vehicle();
  return o;
}
real::NearestFrontierOptions nearestFrontier() {
  real::NearestFrontierOptions o;
  o.vehicle = vehicle();
  return o;
}
}  // namespace

TEST_CASE("Baseline vehicle options survive a YAML round trip field by field", "[io]") {
  real::BaselineVehicle v = vehicle();
  v.bounds.max = Vec3(138, 35, 2.75);
  v.v_max = 2.5;
  v.yaw_rate_max = 0.8;
  v.vehicle_radius = 0.45;
  v.max_range = 8.0;
  v.trajectory_length = 3.5;
  v.resolution = 0.2;
  v.camera = real::PinholeCamera::fromFov(1.2, 0.9, 200, 150, 6.0);
  v.map.insertion = real::InsertionMode::Exact;
  v.map.prob_hit = 0.8;
  v.map.clear_no_return = true;
  v.startup_free_radius = 0.9;
  v.spin_angle = 3.0;
  v.check_period = 0.25;
  v.sample_spacing = 0.05;
  v.leg_acceleration_max = 2.5;
  const std::string text = real::dumpBaselineVehicle(v);
  const real::BaselineVehicle back = real::parseBaselineVehicle(text, vehicle());  // defaults differ
  CHECK(back.bounds.max.isApprox(Vec3(138, 35, 2.75)));
  CHECK(back.v_max == 2.5);
  CHECK(back.yaw_rate_max == 0.8);
  CHECK(back.vehicle_radius == 0.45);
  CHECK(back.max_range == 8.0);
  CHECK(back.trajectory_length == 3.5);
  CHECK(back.resolution == 0.2);
  CHECK(back.camera.width == 200);
  CHECK(back.camera.horizontalFov() == Approx(1.2));
  CHECK(back.camera.verticalFov() == Approx(0.9));
  CHECK(back.map.insertion == real::InsertionMode::Exact);
  CHECK(back.map.prob_hit == 0.8);
  CHECK(back.map.clear_no_return);
  REQUIRE(back.startup_free_radius.has_value());
  CHECK(*back.startup_free_radius == 0.9);
  CHECK(back.spin_angle == 3.0);
  CHECK(back.check_period == 0.25);
  CHECK(back.sample_spacing == 0.05);
  CHECK(back.leg_acceleration_max == 2.5);
  CHECK(real::dumpBaselineVehicle(back) == text);  // nothing lost or added
  // An unset optional is written as null and read back unset.
  v.startup_free_radius.reset();
  CHECK_FALSE(real::parseBaselineVehicle(real::dumpBaselineVehicle(v), back).startup_free_radius.has_value());
}

TEST_CASE("NBVP options survive a YAML round trip with their vehicle", "[io]") {
  real::NbvpOptions o = nbvp();
  o.lambda = 0.25;
  o.extension_range = 1.0;  // the published planner's
  o.initial_nodes = 15;
  o.max_nodes = 300;
  o.zero_gain = 2.0;
  o.gain_range = 5.0;
  o.attempts_per_node = 10;
  o.seed = 12345678901234ULL;
  o.vehicle.vehicle_radius = 0.5;
  o.vehicle.camera = real::PinholeCamera::fromFov(1.0, 0.8, 120, 90, 6.0);
  const std::string text = real::dumpNbvpOptions(o);
  const real::NbvpOptions back = real::parseNbvpOptions(text, nbvp());
  CHECK(back.lambda == 0.25);
  REQUIRE(back.extension_range.has_value());
  CHECK(*back.extension_range == 1.0);
  CHECK(back.initial_nodes == 15);
  CHECK(back.max_nodes == 300);
  CHECK(back.zero_gain == 2.0);
  REQUIRE(back.gain_range.has_value());
  CHECK(*back.gain_range == 5.0);
  CHECK(back.attempts_per_node == 10);
  CHECK(back.seed == 12345678901234ULL);
  CHECK(back.vehicle.vehicle_radius == 0.5);
  CHECK(back.vehicle.camera.width == 120);
  CHECK(back.vehicle.camera.horizontalFov() == Approx(1.0));
  CHECK(real::dumpNbvpOptions(back) == text);
  // Absent keys keep the defaults: the vehicle's too.
  const real::NbvpOptions part = real::parseNbvpOptions("lambda: 1.5\nvehicle:\n  v_max: 0.75\n", nbvp());
  CHECK(part.lambda == 1.5);
  CHECK(part.vehicle.v_max == 0.75);
  CHECK(part.max_nodes == nbvp().max_nodes);
  CHECK(part.vehicle.vehicle_radius == nbvp().vehicle.vehicle_radius);
  CHECK_FALSE(part.extension_range.has_value());
}

TEST_CASE("Nearest-frontier options survive a YAML round trip with their vehicle", "[io]") {
  real::NearestFrontierOptions o = nearestFrontier();
  o.goal_distance = 2.0;
  o.min_region_size = 8;
  o.search_margin = 0.1;
  o.sweep_on_arrival = false;
  o.visited_radius = 3.0;
  o.sweep_angle = 3.14;
  o.retarget_in_flight = false;
  o.max_expansions = 5000000000ULL;  // more than 32 bits
  o.vehicle.trajectory_length = 3.5;
  const std::string text = real::dumpNearestFrontierOptions(o);
  const real::NearestFrontierOptions back = real::parseNearestFrontierOptions(text, nearestFrontier());
  CHECK(back.goal_distance == 2.0);
  CHECK(back.min_region_size == 8);
  CHECK(back.search_margin == 0.1);
  CHECK_FALSE(back.sweep_on_arrival);
  CHECK(back.visited_radius == 3.0);
  CHECK(back.sweep_angle == 3.14);
  CHECK_FALSE(back.retarget_in_flight);
  CHECK(back.max_expansions == 5000000000ULL);
  CHECK(back.vehicle.trajectory_length == 3.5);
  CHECK(real::dumpNearestFrontierOptions(back) == text);
}

TEST_CASE("Bad baseline option documents give errors naming the key", "[io]") {
  REQUIRE_THROWS_WITH(real::parseNbvpOptions("lamda: 1\n", nbvp()), "unknown options key 'lamda'");
  REQUIRE_THROWS_WITH(real::parseNbvpOptions("vehicle:\n  v_mx: 1\n", nbvp()), "unknown options key 'vehicle.v_mx'");
  REQUIRE_THROWS_WITH(real::parseNearestFrontierOptions("goal_distance: near\n", nearestFrontier()),
                      Catch::Contains("options key 'goal_distance'"));
  REQUIRE_THROWS_WITH(real::parseNearestFrontierOptions("max_expansions: -5\n", nearestFrontier()),
                      Catch::Contains("options key 'max_expansions'"));
  REQUIRE_THROWS_WITH(real::parseNbvpOptions("lambda: -1\n", nbvp()), "NbvpOptions.lambda must be >= 0, got -1");
  REQUIRE_THROWS_WITH(real::parseNearestFrontierOptions("vehicle:\n  vehicle_radius: 0\n", nearestFrontier()),
                      "NearestFrontierOptions.vehicle.vehicle_radius must be > 0, got 0");
  REQUIRE_THROWS_WITH(real::parseBaselineVehicle("bounds:\n  max: [1, 2]\n", vehicle()),
                      Catch::Contains("'bounds.max' must be a list of 3 numbers"));
  REQUIRE_THROWS_WITH(real::parseBaselineVehicle("map:\n  insertion: fast\n", vehicle()),
                      Catch::Contains("'map.insertion' must be 'downsampled' or 'exact', got 'fast'"));
  REQUIRE_THROWS_WITH(real::parseBaselineVehicle("v_max: [1\n", vehicle()), Catch::Contains("malformed"));
  REQUIRE_THROWS_WITH(real::loadNbvpOptions("/nonexistent/nbvp.yaml", nbvp()),
                      Catch::Contains("cannot read options file '/nonexistent/nbvp.yaml'"));
}

TEST_CASE("A planner options file splits into the Explorer's keys and the baselines' sections", "[io]") {
  real::ExplorerOptions defaults;
  defaults.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)};
  const real::PlannerOptionsFile f = real::parsePlannerOptionsFile(
      "v_max: 2.5\nlocal:\n  gamma: 3\nnbvp:\n  lambda: 0.25\n  vehicle:\n    sample_spacing: 0.05\n"
      "nearest_frontier:\n  goal_distance: 2\n",
      defaults);
  CHECK(f.explorer.v_max == 2.5);
  CHECK(f.explorer.local.gamma == 3.0);
  const real::NbvpOptions n = real::parseNbvpOptions(f.nbvp, nbvp());
  CHECK(n.lambda == 0.25);
  CHECK(n.vehicle.sample_spacing == 0.05);
  CHECK(real::parseNearestFrontierOptions(f.nearest_frontier, nearestFrontier()).goal_distance == 2.0);
  // Without sections: the Explorer's document, sections empty.
  const real::PlannerOptionsFile plain = real::parsePlannerOptionsFile("v_max: 1.0\n", defaults);
  CHECK(plain.explorer.v_max == 1.0);
  CHECK(plain.nbvp.empty());
  CHECK(plain.nearest_frontier.empty());
  CHECK(real::parsePlannerOptionsFile("", defaults).explorer.v_max == defaults.v_max);
  REQUIRE_THROWS_WITH(real::parsePlannerOptionsFile("nbvp: 3\n", defaults),
                      "options key 'nbvp' must be a mapping of keys to values");
  REQUIRE_THROWS_WITH(real::parsePlannerOptionsFile("nbv:\n  lambda: 1\n", defaults),
                      "unknown options key 'nbv.lambda'");
}

TEST_CASE("Baseline options save to a file and load back", "[io]") {
  real::NbvpOptions o = nbvp();
  o.max_nodes = 250;
  const std::string path = "baseline_options_test_nbvp.yaml";
  real::saveNbvpOptions(o, path);
  CHECK(real::loadNbvpOptions(path, nbvp()).max_nodes == 250);
  std::remove(path.c_str());
  REQUIRE_THROWS_WITH(real::saveNbvpOptions(o, "/nonexistent/dir/nbvp.yaml"),
                      "cannot write options file '/nonexistent/dir/nbvp.yaml'");
}
