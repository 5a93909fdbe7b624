// What the baselines' vehicle flies between graph or tree nodes (baseline_vehicle.hpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <real/baselines/baseline_vehicle.hpp>

using real::Vec3;

namespace {

/// Largest speed and acceleration of `t`, sampled 1 ms apart.
std::pair<double, double> peaks(const real::Trajectory& t) {
  double v = 0.0, a = 0.0;
  for (double s = t.startTime(); s <= t.endTime(); s += 1e-3) {
    const real::FlatState x = t.sample(s);
    v = std::max(v, x.v_W.norm());
    a = std::max(a, x.a_W.norm());
  }
  return {v, a};
}

}  // namespace

TEST_CASE("A straight leg keeps v_max and leg_acceleration_max however short it is", "[baselines]") {
  const real::BaselineVehicle vehicle;  // v_max 1.5 m/s, 4 m/s^2
  for (const double length : {0.05, 0.3, 1.0, 3.0, 8.0}) {
    const Vec3 a(1, 2, 1.5), b = a + length * Vec3(0.6, 0.8, 0.0);
    const real::Trajectory t =
        real::straightFlight(a, 0.9, b, 0.9, 2.0, vehicle.v_max, vehicle.yaw_rate_max, vehicle.leg_acceleration_max);
    const auto [v, acc] = peaks(t);
    INFO("leg " << length << " m: " << t.endTime() - t.startTime() << " s, peak " << v << " m/s, " << acc << " m/s^2");
    CHECK(v <= vehicle.v_max * (1 + 1e-6));
    CHECK(acc <= vehicle.leg_acceleration_max * (1 + 1e-3));
    CHECK((t.sample(t.endTime()).p_W - b).norm() < 1e-9);
    // Not slower than it has to be: one of the two limits is reached (the yaw does not turn).
    CHECK(std::max(v / vehicle.v_max, acc / vehicle.leg_acceleration_max) > 0.99);
  }
  // Without the acceleration limit a 5 cm leg lasts the 0.1 s floor and peaks near 38 m/s^2.
  const real::Trajectory quick = real::straightFlight(Vec3(0, 0, 1), 0.0, Vec3(0.05, 0, 1), 0.0, 0.0, 1.5, 1.0,
                                                      std::numeric_limits<double>::infinity());
  CHECK(peaks(quick).second > 30.0);
  real::BaselineVehicle bad;
  bad.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(10, 10, 3)};
  bad.leg_acceleration_max = 0.0;
  CHECK_THROWS_WITH(bad.validate("vehicle"), Catch::Contains("vehicle.leg_acceleration_max"));
}
