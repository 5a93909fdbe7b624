#include <catch2/catch.hpp>

#include <cmath>

#include "real/sim/vehicle.hpp"

using real::FlatState;
using real::Vec3;
using real::sim::Vehicle;
using real::sim::VehicleOptions;
using real::sim::VehicleState;

namespace {

VehicleState at(const Vec3& p, double yaw = 0.0) {
  VehicleState s;
  s.p_W = p;
  s.yaw = yaw;
  return s;
}

// A circle of radius R flown at speed v, heading along the tangent (yaw rate v / R).
FlatState circle(double t, double R, double v) {
  FlatState s;
  const double w = v / R;
  s.p_W = Vec3(R * std::cos(w * t), R * std::sin(w * t), 1.0);
  s.v_W = Vec3(-v * std::sin(w * t), v * std::cos(w * t), 0.0);
  s.yaw = real::wrapAngle(w * t + M_PI / 2);
  s.time = t;
  return s;
}

}  // namespace

TEST_CASE("Exact tracking reproduces the reference and its path length", "[sim][vehicle]") {
  const double R = 4.0, v = 2.0;  // yaw rate 0.5 rad/s: below the limit, so yaw is exact too
  Vehicle vehicle(at(circle(0, R, v).p_W, circle(0, R, v).yaw));
  vehicle.follow([&](double t) { return circle(t, R, v); });
  std::vector<VehicleState> trace;
  vehicle.advanceTo(5.0, &trace);
  REQUIRE(trace.size() == 500);  // 5 s at the default 0.01 s step
  CHECK(trace.back().time == 5.0);
  double chords = (trace.front().p_W - circle(0, R, v).p_W).norm();
  for (std::size_t k = 0; k < trace.size(); ++k) {
    const FlatState r = circle(trace[k].time, R, v);
    REQUIRE(trace[k].p_W == r.p_W);
    REQUIRE(trace[k].v_W == r.v_W);
    REQUIRE(std::abs(real::wrapAngle(trace[k].yaw - r.yaw)) < 1e-12);
    if (k > 0) chords += (trace[k].p_W - trace[k - 1].p_W).norm();
  }
  CHECK(vehicle.pathLength() == Approx(chords).epsilon(1e-12));
  // The chord sum falls short of the arc v T by (v T) (w h)^2 / 24 = 10 * 2.5e-5 / 24 ~ 1e-5.
  CHECK(vehicle.pathLength() == Approx(v * 5.0).margin(2e-5));
  CHECK(vehicle.pathLength() < v * 5.0);
  CHECK(vehicle.meanSpeed() == Approx(v).margin(1e-5));
}

TEST_CASE("Yaw follows the reference no faster than the yaw-rate limit", "[sim][vehicle]") {
  Vehicle vehicle(at(Vec3::Zero(), 0.0));
  FlatState target;
  target.yaw = M_PI / 2;
  vehicle.follow([&](double t) { FlatState s = target; s.time = t; return s; });
  vehicle.advanceTo(1.0);
  // 1.0 rad/s for 1 s: 100 steps of 0.01 rad, rounding ~1e-15 each.
  CHECK(vehicle.state().yaw == Approx(1.0).margin(1e-12));
  CHECK(vehicle.state().yaw_rate == Approx(1.0).margin(1e-9));
  vehicle.advanceTo(2.0);
  CHECK(vehicle.state().yaw == Approx(M_PI / 2).margin(1e-12));
  CHECK(vehicle.state().yaw_rate == Approx(0.0).margin(1e-9));
  // Across +-pi the vehicle turns the short way: from pi/2 to -3.0 is +1.712 rad through pi.
  target.yaw = -3.0;
  vehicle.advanceTo(2.5);
  CHECK(vehicle.state().yaw == Approx(M_PI / 2 + 0.5).margin(1e-12));
}

TEST_CASE("First-order lag matches its exact solution", "[sim][vehicle]") {
  VehicleOptions options;
  options.tracking = VehicleOptions::Tracking::FirstOrderLag;
  options.time_constant = 0.2;
  SECTION("a step decays as exp(-t / tau)") {
    Vehicle vehicle(at(Vec3::Zero()), options);
    FlatState goal;
    goal.p_W = Vec3(1.0, -2.0, 0.5);
    vehicle.follow([&](double t) { FlatState s = goal; s.time = t; return s; });
    vehicle.advanceTo(0.4);
    // 40 exact steps of e^{-h/tau}: relative error of the product ~40 roundings.
    const Vec3 expected = goal.p_W * (1.0 - std::exp(-0.4 / 0.2));
    CHECK((vehicle.state().p_W - expected).norm() < 1e-12);
  }
  SECTION("a ramp is trailed by the discrete steady-state lag, close to v tau") {
    Vehicle vehicle(at(Vec3::Zero()), options);
    const double v = 3.5;
    vehicle.follow([&](double t) {
      FlatState s;
      s.p_W = Vec3(v * t, 0, 0);
      s.v_W = Vec3(v, 0, 0);
      s.time = t;
      return s;
    });
    vehicle.advanceTo(10.0);  // 50 time constants: the transient is e^-50 ~ 2e-22 of it
    const double a = std::exp(-options.step / options.time_constant);
    const double lag = v * 10.0 - vehicle.state().p_W.x();
    CHECK(lag == Approx(v * options.step * a / (1.0 - a)).epsilon(1e-9));
    CHECK(lag == Approx(v * options.time_constant).epsilon(0.03));  // h / tau = 0.05: ~2.5 % off
    CHECK(vehicle.state().v_W.x() == Approx(v).epsilon(1e-9));
  }
}

TEST_CASE("Vehicle rejects bad input and keeps its state", "[sim][vehicle]") {
  VehicleOptions bad;
  bad.yaw_rate_max = 0.0;
  REQUIRE_THROWS_WITH(Vehicle(at(Vec3::Zero()), bad), "VehicleOptions.yaw_rate_max must be > 0, got 0");
  REQUIRE_THROWS_WITH(Vehicle(at(Vec3(NAN, 0, 0))), Catch::StartsWith("Vehicle start.p_W must be finite"));
  Vehicle vehicle(at(Vec3(1, 2, 3)));
  vehicle.advanceTo(1.0);
  REQUIRE_THROWS_WITH(vehicle.advanceTo(0.5), "Vehicle::advanceTo t = 0.5 lies before the vehicle's time 1");
  vehicle.follow([](double t) {
    FlatState s;
    s.p_W = Vec3(t > 1.5 ? NAN : 1.0, 2, 3);
    s.time = t;
    return s;
  });
  std::vector<VehicleState> trace;
  REQUIRE_THROWS_WITH(vehicle.advanceTo(2.0, &trace), Catch::StartsWith("Vehicle reference(t = 1.51).p_W must be finite"));
  CHECK(vehicle.time() == 1.0);
  CHECK(vehicle.state().p_W == Vec3(1, 2, 3));
  CHECK(trace.empty());
  CHECK(vehicle.pathLength() == 0.0);
}
