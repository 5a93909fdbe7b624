#include <catch2/catch.hpp>

#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <real/explorer/explorer_options.hpp>

using real::Vec3;

namespace {

real::ExplorerOptions base() {
  real::ExplorerOptions o;
  o.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(24, 28, 3)};
  return o;
}

using Setter = std::function<void(real::ExplorerOptions&, double)>;

/// Every floating-point option a host sets (the module fields that resolved() overwrites are
/// left out: they are documented as overwritten), with the field name its message must carry.
const std::vector<std::pair<std::string, Setter>>& doubleFields() {
  using O = real::ExplorerOptions;
  static const std::vector<std::pair<std::string, Setter>> fields{
      {"bounds.min", [](O& o, double v) { o.bounds.min.y() = v; }},
      {"bounds.max", [](O& o, double v) { o.bounds.max.z() = v; }},
      {"v_max", [](O& o, double v) { o.v_max = v; }},
      {"yaw_rate_max", [](O& o, double v) { o.yaw_rate_max = v; }},
      {"yaw_acceleration_max", [](O& o, double v) { o.yaw_acceleration_max = v; }},
      {"vehicle_radius", [](O& o, double v) { o.vehicle_radius = v; }},
      {"max_range", [](O& o, double v) { o.max_range = v; }},
      {"trajectory_length", [](O& o, double v) { o.trajectory_length = v; }},
      {"resolution", [](O& o, double v) { o.resolution = v; }},
      {"tracking_tolerance", [](O& o, double v) { o.tracking_tolerance = v; }},
      {"replan_fraction", [](O& o, double v) { o.replan_fraction = v; }},
      {"cruise_after_step", [](O& o, double v) { o.cruise_after_step = v; }},
      {"global_check_period", [](O& o, double v) { o.global_check_period = v; }},
      {"max_distance", [](O& o, double v) { o.escape.max_distance = v; }},
      {"step", [](O& o, double v) { o.escape.step = v; }},
      {"speed", [](O& o, double v) { o.escape.speed = v; }},
      {"fx", [](O& o, double v) { o.camera.fx = v; }},
      {"cy", [](O& o, double v) { o.camera.cy = v; }},
      {"spin_angle", [](O& o, double v) { o.startup.spin_angle = v; }},
      {"free_radius", [](O& o, double v) { o.startup.free_radius = v; }},
      {"prob_hit", [](O& o, double v) { o.map.prob_hit = v; }},
      {"prob_miss", [](O& o, double v) { o.map.prob_miss = v; }},
      {"clamp_min", [](O& o, double v) { o.map.clamp_min = v; }},
      {"clamp_max", [](O& o, double v) { o.map.clamp_max = v; }},
      {"occupancy_threshold", [](O& o, double v) { o.map.occupancy_threshold = v; }},
      {"min_shift", [](O& o, double v) { o.reanchor.min_shift = v; }},
      {"submap_min_shift", [](O& o, double v) { o.reanchor.submap_min_shift = v; }},
      {"anchor_spacing", [](O& o, double v) { o.reanchor.anchor_spacing = v; }},
      {"anchor_yaw", [](O& o, double v) { o.reanchor.anchor_yaw = v; }},
      {"max_radius", [](O& o, double v) { o.clusters.max_radius = v; }},
      {"DormantFrontierOptions.max_distance", [](O& o, double v) { o.dormant_frontier.max_distance = v; }},
      {"pitch_spread", [](O& o, double v) { o.peacock.pitch_spread = v; }},
      {"yaw_spread", [](O& o, double v) { o.peacock_yaw_spread = v; }},
      {"second_yaw_spread", [](O& o, double v) { o.peacock.second_yaw_spread = v; }},
      {"end_yaw_ratio", [](O& o, double v) { o.peacock.end_yaw_ratio = v; }},
      {"PeacockOptions.sample_spacing", [](O& o, double v) { o.peacock.sample_spacing = v; }},
      {"max_speed_ratio", [](O& o, double v) { o.peacock.max_speed_ratio = v; }},
      {"max_duration_stretch", [](O& o, double v) { o.peacock.max_duration_stretch = v; }},
      {"follow_heading_min_speed", [](O& o, double v) { o.peacock.follow_heading_min_speed = v; }},
      {"follow_heading_tolerance", [](O& o, double v) { o.peacock.follow_heading_tolerance = v; }},
      {"gamma", [](O& o, double v) { o.local.gamma = v; }},
      {"lambda", [](O& o, double v) { o.local.lambda = v; }},
      {"node_spacing", [](O& o, double v) { o.graph.node_spacing = v; }},
      {"zeta", [](O& o, double v) { o.global.zeta = v; }},
      {"sight_radius", [](O& o, double v) { o.global.sight_radius = v; }},
      {"sight_stop_distance", [](O& o, double v) { o.global.sight_stop_distance = v; }},
      {"speed_factor", [](O& o, double v) { o.flight.speed_factor = v; }},
      {"RefinementOptions.sample_spacing", [](O& o, double v) { o.flight.refinement.sample_spacing = v; }},
      {"deceleration", [](O& o, double v) { o.flight.braking.deceleration = v; }},
      {"min_duration", [](O& o, double v) { o.flight.braking.min_duration = v; }},
      {"BrakingOptions.sample_spacing", [](O& o, double v) { o.flight.braking.sample_spacing = v; }},
      {"tau_slope", [](O& o, double v) { o.loop.tau_slope = v; }},
      {"tau_offset", [](O& o, double v) { o.loop.tau_offset = v; }},
      {"kappa_slope", [](O& o, double v) { o.loop.kappa_slope = v; }},
      {"kappa_offset", [](O& o, double v) { o.loop.kappa_offset = v; }},
      {"unknown_probe_radius", [](O& o, double v) { o.unknown_probe_radius = v; }},
  };
  return fields;
}

}  // namespace

TEST_CASE("Every NaN or infinite option is rejected by validate() naming its field", "[explorer][options]") {
  REQUIRE_NOTHROW(base().validate());
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    for (const auto& [name, set] : doubleFields()) {
      real::ExplorerOptions o = base();
      set(o, bad);
      INFO(name << " = " << bad);
      REQUIRE_THROWS_WITH(o.validate(), Catch::Contains(name));
    }
  }
}

TEST_CASE("Absurd magnitudes are rejected with the field, the value and the accepted range", "[explorer][options]") {
  const auto rejects = [](const std::function<void(real::ExplorerOptions&)>& set, const std::string& message) {
    real::ExplorerOptions o = base();
    set(o);
    INFO(message);
    REQUIRE_THROWS_WITH(o.validate(), message);
  };
  rejects([](auto& o) { o.yaw_rate_max = 1e300; }, "ExplorerOptions.yaw_rate_max must be in (0, 10] rad/s, got 1e+300");
  rejects([](auto& o) { o.v_max = 1e300; }, "ExplorerOptions.v_max must be in (0, 20] m/s, got 1e+300");
  rejects([](auto& o) { o.yaw_acceleration_max = 1e300; },
          "ExplorerOptions.yaw_acceleration_max must be in (0, 100] rad/s^2, got 1e+300");
  rejects([](auto& o) { o.vehicle_radius = 1e300; }, "ExplorerOptions.vehicle_radius must be in (0, 5] m, got 1e+300");
  rejects([](auto& o) { o.max_range = 1e300; }, "ExplorerOptions.max_range must be in (0, 100] m, got 1e+300");
  // These two used to fail deep in the planner as NaN polynomial coefficients or isSphereFree.
  rejects([](auto& o) { o.trajectory_length = 1e300; }, "ExplorerOptions.trajectory_length must be in (0, 20] m, got 1e+300");
  rejects([](auto& o) { o.cruise_after_step = 1e300; }, "ExplorerOptions.cruise_after_step must be in [0, 5] s, got 1e+300");
  rejects([](auto& o) { o.resolution = 1e300; }, "ExplorerOptions.resolution must be in (0, 5] m, got 1e+300");
  rejects([](auto& o) { o.startup.free_radius = 1e300; }, "ExplorerOptions.startup.free_radius must be in [0, 10] m, got 1e+300");
  rejects([](auto& o) { o.flight.speed_factor = std::numeric_limits<double>::infinity(); },
          "GraphFlightOptions.speed_factor must be in [1, 2], got inf");
  rejects([](auto& o) { o.flight.speed_factor = 1e300; }, "GraphFlightOptions.speed_factor must be in [1, 2], got 1e+300");
  rejects([](auto& o) { o.unknown_probe_radius = 1e300; },
          "ExplorerOptions.unknown_probe_radius must be in (0, 10] m, got 1e+300");
  rejects([](auto& o) { o.unknown_probe_radius = 0.0; }, "ExplorerOptions.unknown_probe_radius must be in (0, 10] m, got 0");
  rejects([](auto& o) { o.small_cluster_min_unknown = -1; },
          "ExplorerOptions.small_cluster_min_unknown must be >= 0, got -1");
  rejects([](auto& o) { o.large_cluster_size = 0; }, "ExplorerOptions.large_cluster_size must be >= 1, got 0");
  // The ends of each range are accepted.
  real::ExplorerOptions edge = base();
  edge.max_range = 100.0;
  edge.yaw_acceleration_max = 100.0;
  edge.vehicle_radius = 5.0;
  edge.cruise_after_step = 5.0;
  edge.startup.free_radius = 0.0;
  edge.flight.speed_factor = 2.0;
  CHECK_NOTHROW(edge.validate());
}

TEST_CASE("An infinite flight sample spacing is blamed on itself, not on the graph radius derived from it",
          "[explorer][options]") {
  real::ExplorerOptions o = base();
  o.flight.refinement.sample_spacing = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(o.validate(), "RefinementOptions.sample_spacing must be > 0, got inf");
}

TEST_CASE("A camera mount that is not rigid is rejected", "[explorer][options]") {
  real::ExplorerOptions scaled = base();
  scaled.T_BC.linear() *= 2.0;
  REQUIRE_THROWS_WITH(scaled.validate(), Catch::StartsWith("ExplorerOptions.T_BC must be rigid") &&
                                             Catch::Contains("rotation columns of length (2, 2, 2), determinant 8"));
  real::ExplorerOptions mirrored = base();
  mirrored.T_BC.linear().col(0) *= -1.0;  // orthonormal, but a reflection
  REQUIRE_THROWS_WITH(mirrored.validate(), Catch::Contains("determinant -1"));
  real::ExplorerOptions projective = base();
  projective.T_BC.matrix()(3, 0) = 0.5;
  REQUIRE_THROWS_WITH(projective.validate(), Catch::Contains("last row (0.5, 0, 0, 1)"));
  real::ExplorerOptions moved = base();
  moved.T_BC.translation() = Vec3(0.1, 0.0, -0.05);
  moved.T_BC.rotate(Eigen::AngleAxisd(0.3, Vec3::UnitX()));
  CHECK_NOTHROW(moved.validate());
}
