#include "real/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "real/core/error.hpp"

namespace real::sim {

void VehicleOptions::validate() const {
  real::detail::requirePositive(time_constant, "VehicleOptions.time_constant");
  real::detail::requirePositive(yaw_rate_max, "VehicleOptions.yaw_rate_max");
  real::detail::requirePositive(step, "VehicleOptions.step");
}

Vehicle::Vehicle(const VehicleState& start, const VehicleOptions& options)
    : options_(options), state_(start), start_time_(start.time) {
  options.validate();
  real::detail::requireFinite(start.time, "Vehicle start.time");
  real::detail::requireFinite(start.p_W, "Vehicle start.p_W");
  real::detail::requireFinite(start.yaw, "Vehicle start.yaw");
  state_.v_W.setZero();
  state_.yaw = wrapAngle(start.yaw);
  state_.yaw_rate = 0.0;
  hover();
}

void Vehicle::follow(Reference reference) {
  if (!reference) {
    hover();
    return;
  }
  reference_ = std::move(reference);
}

void Vehicle::hover() {
  FlatState hold;
  hold.p_W = state_.p_W;
  hold.yaw = state_.yaw;
  reference_ = [hold](double t) {
    FlatState s = hold;
    s.time = t;
    return s;
  };
}

void Vehicle::relocate(const Vec3& p_W, double yaw) {
  real::detail::requireFinite(p_W, "Vehicle::relocate p_W");
  real::detail::requireFinite(yaw, "Vehicle::relocate yaw");
  state_.p_W = p_W;
  state_.yaw = wrapAngle(yaw);
}

double Vehicle::meanSpeed() const {
  const double elapsed = state_.time - start_time_;
  return elapsed > 0.0 ? path_length_ / elapsed : 0.0;
}

VehicleState Vehicle::step(const VehicleState& from, double h) const {
  const FlatState r = reference_(from.time + h);
  r.validate("Vehicle reference(t = " + real::detail::toString(from.time + h) + ")");
  VehicleState to;
  to.time = from.time + h;
  const bool lag = options_.tracking == VehicleOptions::Tracking::FirstOrderLag;
  const double keep = lag ? std::exp(-h / options_.time_constant) : 0.0;
  if (lag) {
    to.p_W = r.p_W + (from.p_W - r.p_W) * keep;
    to.v_W = (to.p_W - from.p_W) / h;
  } else {
    to.p_W = r.p_W;
    to.v_W = r.v_W;
  }
  const double max_turn = options_.yaw_rate_max * h;
  const double turn = std::clamp(wrapAngle(r.yaw - from.yaw) * (1.0 - keep), -max_turn, max_turn);
  to.yaw = wrapAngle(from.yaw + turn);
  to.yaw_rate = turn / h;
  return to;
}

void Vehicle::advanceTo(double t, std::vector<VehicleState>* trace) {
  real::detail::requireFinite(t, "Vehicle::advanceTo t");
  real::detail::require(t >= state_.time, "Vehicle::advanceTo t = " + real::detail::toString(t) +
                                        " lies before the vehicle's time " + real::detail::toString(state_.time));
  // Work on copies so that a bad reference leaves the vehicle (and the trace) as it was.
  VehicleState s = state_;
  double length = path_length_;
  std::vector<VehicleState> steps;
  // Step k ends at t0 + k h, computed from the count rather than accumulated, so rounding does
  // not drift the step grid over a long call.
  const double t0 = state_.time, h = options_.step;
  for (long k = 1;; ++k) {
    const double tk = std::min(t, t0 + static_cast<double>(k) * h);
    if (!(tk > s.time)) break;
    const VehicleState next = step(s, tk - s.time);
    length += (next.p_W - s.p_W).norm();
    s = next;
    if (trace) steps.push_back(s);
  }
  state_ = s;
  path_length_ = length;
  if (trace) trace->insert(trace->end(), steps.begin(), steps.end());
}

}  // namespace real::sim
