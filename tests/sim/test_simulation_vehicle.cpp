// The vehicle model inside simulate(): with SimulationOptions::vehicle the true vehicle flies
// the agent's setpoints through Vehicle's tracking lag and yaw-rate limit, and the camera, the
// records and the ground-truth collision check see the flown path; without it the setpoints
// are flown exactly. Scripted agents in simple rooms, perfect odometry, so every expectation
// is worked out from the lag model alone.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "scripted_agent.hpp"

#include "real/sim/simulation.hpp"
#include "real/sim/vehicle.hpp"

using real::FlatState;
using real::Trajectory;
using real::Vec3;
using namespace real::sim;
using namespace real::sim::test;

namespace {

VehicleOptions lag(double time_constant, double yaw_rate_max = 1.0) {
  VehicleOptions v;
  v.tracking = VehicleOptions::Tracking::FirstOrderLag;
  v.time_constant = time_constant;
  v.yaw_rate_max = yaw_rate_max;
  return v;
}

/// An agent that flies `flight` (planned once, at t = 0, from the start it is handed).
ScriptedAgent flying(const real::Aabb& bounds, std::function<Trajectory(const FlatState&)> flight) {
  return ScriptedAgent(bounds, 0.3, [flight](const FlatState& s, Trajectory& t) {
    t = flight(s);
    return flyOn();
  });
}

/// The lag model's flown positions for a reference, by its defining recursion at step h:
/// p_{k+1} = r(t_{k+1}) + (p_k - r(t_{k+1})) e^{-h/tau} (docs/simulation.md, "Vehicle").
struct LagReference {
  Vec3 p_W;
  double t = 0.0;
  void advance(const Trajectory& r, double to, double h, double tau) {
    while (t < to - 1e-12) {
      t = std::min(to, t + h);
      const Vec3 target = r.sample(t).p_W;
      p_W = target + (p_W - target) * std::exp(-h / tau);
    }
  }
};

}  // namespace

TEST_CASE("With a tracking lag a straight flight trails the plan by the lag model's distance", "[sim][simulation][vehicle]") {
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(12, 6, 3)};
  const World world = room(interior);
  const Vec3 start(1.5, 3.0, 1.5), v(1.0, 0.0, 0.0);
  auto agent = flying(interior, [&](const FlatState& s) { return polynomialFlight(s.time, 8.0, s.p_W, v); });
  SimulationOptions options = scriptedOptions(8.0);
  options.vehicle = lag(0.2);
  const RunRecord r = simulate(roomTask(world, interior, start), agent, options);
  REQUIRE(r.outcome == RunRecord::Outcome::Timeout);
  // The discrete steady-state lag of a ramp at speed |v| (vehicle.hpp): |v| h a / (1 - a),
  // a = e^{-h/tau}; 0.195 m at h = 0.01 s, tau = 0.2 s (v tau = 0.2 m in continuous time).
  const double h = options.vehicle->step, a = std::exp(-h / options.vehicle->time_constant);
  const double expected = v.norm() * h * a / (1.0 - a);
  int checked = 0;
  for (const auto& sample : r.trajectory_gt) {
    if (sample.t < 3.0) continue;  // 15 time constants: the start transient is e^-15 ~ 3e-7 of the lag
    const Vec3 planned = agent.trajectory().sample(sample.t).p_W;
    INFO("t = " << sample.t);
    REQUIRE(planned.x() - sample.p_W.x() == Approx(expected).margin(1e-6));
    REQUIRE(std::abs(planned.y() - sample.p_W.y()) < 1e-9);
    REQUIRE(std::abs(planned.z() - sample.p_W.z()) < 1e-9);
    ++checked;
  }
  CHECK(checked >= 40);  // 5 s of frames at 10 Hz

  SECTION("without the vehicle model the plan is flown exactly") {
    SimulationOptions exact = scriptedOptions(8.0);
    auto exact_agent = flying(interior, [&](const FlatState& s) { return polynomialFlight(s.time, 8.0, s.p_W, v); });
    const RunRecord e = simulate(roomTask(world, interior, start), exact_agent, exact);
    for (const auto& sample : e.trajectory_gt) {
      REQUIRE((exact_agent.trajectory().sample(sample.t).p_W - sample.p_W).norm() < 1e-12);
    }
  }
}

TEST_CASE("With a tracking lag a turning flight follows the lag model and its yaw rate stays limited", "[sim][simulation][vehicle]") {
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(12, 6, 3)};
  const World world = room(interior);
  const Vec3 start(1.5, 1.5, 1.5);
  // A parabolic turn to the left at 1.2 m/s forward, the heading commanded to spin at 2 rad/s:
  // twice the vehicle's limit.
  const double commanded_yaw_rate = 2.0, limit = 1.0;
  auto agent = flying(interior, [&](const FlatState& s) {
    return polynomialFlight(s.time, 6.0, s.p_W, Vec3(1.2, 0, 0), Vec3(0, 0.15, 0), s.yaw, commanded_yaw_rate);
  });
  SimulationOptions options = scriptedOptions(6.0);
  options.vehicle = lag(0.3, limit);
  const RunRecord r = simulate(roomTask(world, interior, start), agent, options);

  LagReference model{start};
  double largest_deviation = 0.0, fastest_turn = 0.0;
  for (std::size_t k = 0; k < r.trajectory_gt.size(); ++k) {
    const auto& sample = r.trajectory_gt[k];
    model.advance(agent.trajectory(), sample.t, options.vehicle->step, options.vehicle->time_constant);
    // 1e-9 m: the model's step grid is 0.01 j s, the simulation's 0.01 s past each 0.02 s step,
    // a few ulps of time apart, at ~1.2 m/s.
    INFO("t = " << sample.t);
    REQUIRE((sample.p_W - model.p_W).norm() < 1e-9);
    largest_deviation = std::max(largest_deviation, (agent.trajectory().sample(sample.t).p_W - sample.p_W).norm());
    if (k > 0) {
      const double dt = sample.t - r.trajectory_gt[k - 1].t;
      const double rate = std::abs(real::wrapAngle(sample.yaw - r.trajectory_gt[k - 1].yaw)) / dt;
      REQUIRE(rate <= limit * (1.0 + 1e-9));
      fastest_turn = std::max(fastest_turn, rate);
    }
  }
  // The lag is visible (about v tau = 0.36 m), and the heading turned at the limit, not at the
  // commanded 2 rad/s (the frames are 0.1 s apart, five steps at the limit each).
  CHECK(largest_deviation > 0.3);
  CHECK(fastest_turn == Approx(limit).epsilon(1e-6));
}

TEST_CASE("Collisions are checked on the flown path, not the planned one", "[sim][simulation][vehicle]") {
  // An L-shaped flight round a pillar: 6.4 m along +x at y = 1.5, then up +y at x = 7.9, at
  // 2 m/s, the turn replanned at t = 3.2 s (on the 0.02 s step grid). The plan keeps 0.5 m from
  // the pillar (x <= 7.4, y >= 2.1), clear of the 0.3 m body; the lagged vehicle (tau = 0.6 s,
  // 1.2 m behind) cuts the corner into it.
  const real::Aabb interior{Vec3(0, 0, 0), Vec3(12, 8, 3)};
  World world = room(interior);
  addBox(world, Vec3(5.2, 4.55, 1.5), Vec3(4.4, 4.9, 3.0), 0.0, "pillar");
  const Vec3 start(1.5, 1.5, 1.5);
  const double speed = 2.0, corner_time = 6.4 / speed;
  const auto script = [&](const FlatState& s, Trajectory& t) {
    if (s.time < corner_time - 1e-6) {
      t = polynomialFlight(s.time, corner_time - s.time, s.p_W, Vec3(speed, 0, 0));
      return flyOn(corner_time);
    }
    t = polynomialFlight(s.time, 2.5, s.p_W, Vec3(0, speed, 0));
    return flyOn();
  };
  const SimulationTask task = roomTask(world, interior, start);

  SECTION("flown exactly, the plan is clear") {
    ScriptedAgent agent(interior, 0.3, script);
    const RunRecord r = simulate(task, agent, scriptedOptions(corner_time + 2.0));
    CHECK(r.collisions == 0);
    CHECK(r.outcome == RunRecord::Outcome::Timeout);
  }
  SECTION("flown with the lag, the vehicle hits the pillar where the lag model says") {
    ScriptedAgent agent(interior, 0.3, script);
    SimulationOptions options = scriptedOptions(corner_time + 2.0);
    options.vehicle = lag(0.6);
    const RunRecord r = simulate(task, agent, options);
    REQUIRE(r.outcome == RunRecord::Outcome::Collision);
    REQUIRE(r.collisions == 1);
    // First step of the lag model (the planned L, rebuilt here) within the body radius of the
    // pillar's box: the contact lies on the step that ends there.
    const Trajectory leg1 = polynomialFlight(0.0, corner_time, start, Vec3(speed, 0, 0));
    const Trajectory leg2 = polynomialFlight(corner_time, 2.5, Vec3(7.9, 1.5, 1.5), Vec3(0, speed, 0));
    Vec3 p = start;
    double t_touch = 0.0;
    const double h = options.vehicle->step, keep = std::exp(-h / options.vehicle->time_constant);
    for (double t = h; t < corner_time + 2.0; t += h) {
      const Vec3 target = (t < corner_time ? leg1 : leg2).sample(t).p_W;
      p = target + (p - target) * keep;
      const double dx = std::max(p.x() - 7.4, 0.0), dy = std::max(2.1 - p.y(), 0.0);
      if (std::hypot(dx, dy) <= options.body_radius) {
        t_touch = t;
        break;
      }
    }
    REQUIRE(t_touch > corner_time);  // it happens after the turn, as designed
    const auto crash = std::find_if(r.events.begin(), r.events.end(), [](const RunEvent& e) { return e.kind == "collision"; });
    REQUIRE(crash != r.events.end());
    // (The swept chord between two steps could touch a step early: 2 h of slack.)
    CHECK(crash->t > t_touch - 2 * h);
    CHECK(crash->t <= t_touch + 1e-9);
    CHECK(r.sim_time_s == crash->t);
  }
}

TEST_CASE("Bad vehicle options and compute times are refused naming the field and value", "[sim][simulation][vehicle]") {
  SimulationOptions o;
  o.vehicle = lag(-0.1);
  REQUIRE_THROWS_WITH(o.validate(), "SimulationOptions.vehicle: VehicleOptions.time_constant must be > 0, got -0.1");
  o.vehicle = lag(0.2, std::nan(""));
  REQUIRE_THROWS_WITH(o.validate(), "SimulationOptions.vehicle: VehicleOptions.yaw_rate_max must be > 0, got nan");
  o.vehicle = lag(std::numeric_limits<double>::infinity());
  REQUIRE_THROWS_WITH(o.validate(), "SimulationOptions.vehicle: VehicleOptions.time_constant must be > 0, got inf");
  o.vehicle->time_constant = 0.2;
  o.vehicle->step = 0.0;
  REQUIRE_THROWS_WITH(o.validate(), "SimulationOptions.vehicle: VehicleOptions.step must be > 0, got 0");

  const real::Aabb interior{Vec3(0, 0, 0), Vec3(6, 6, 3)};
  const World world = room(interior);
  auto agent = flying(interior, [](const FlatState& s) { return polynomialFlight(s.time, 5.0, s.p_W, Vec3::Zero()); });
  SimulationOptions negative = scriptedOptions(2.0);
  negative.compute_time = [](const AgentStep&, double) { return -0.5; };
  REQUIRE_THROWS_WITH(simulate(roomTask(world, interior, Vec3(3, 3, 1.5)), agent, negative),
                      "SimulationOptions.compute_time must return a finite time >= 0, got -0.5 at t = 0");
}
