#pragma once

#include "real/core/types.hpp"
#include "real/trajectory/trajectory.hpp"

namespace real {

/// Options of the braking primitive (the safe stop the Explorer makes at a dead end before
/// global planning, section III.E).
struct BrakingOptions {
  double deceleration = 2.0;     ///< [m/s^2] nominal mean deceleration: stop distance |v|^2 / (2 a)
  double min_duration = 0.5;     ///< [s] shortest stop (also used when already at rest)
  double sample_spacing = 0.1;   ///< [m] largest arc length between returned sample points

  /// Throws real::Error naming the field and value unless every field is > 0 and finite.
  void validate() const;
};

enum class BrakingStatus {
  Found,    ///< trajectory comes to rest with every sample within max_distance of the start
  TooFast,  ///< no candidate stop stays within max_distance; trajectory is empty
};

/// The value's name, e.g. "found" (static storage).
inline const char* toString(BrakingStatus value) {
  switch (value) {
    case BrakingStatus::Found: return "found";
    case BrakingStatus::TooFast: return "too-fast";
  }
  return "unknown";
}

struct BrakingResult {
  BrakingStatus status = BrakingStatus::TooFast;
  Trajectory trajectory;     ///< starts at start.time at the start state, ends at rest
  PathSamples samples;       ///< points along it for collision checks
  double stop_distance = 0;  ///< [m] distance from the start to the rest point
};

/// A minimum-snap stop (eq. 2-3) from the state (p, v, a, j) to rest (v = a = j = 0) at
///   p_stop = p + s v / |v|,   s = min(|v|^2 / (2 deceleration), max_distance),
/// i.e. straight ahead along the current motion, over T = max(2 s / |v|, min_duration) (the
/// mean speed |v| / 2 of a linear slow-down). A start that still accelerates forward can make
/// the polynomial overshoot p_stop; then shorter stops s, s/2, s/4 (and T scaled 0.75, 0.5) are
/// tried and the first whose samples all lie within max_distance of p is returned. The yaw rate
/// is brought smoothly from start.yaw_rate to zero (smoothYaw to start.yaw + yaw_rate T / 2,
/// where a linearly decaying rate would end), so a yawing vehicle does not swing back.
/// Throws real::Error naming the field when start or max_distance is not finite / >= 0.
BrakingResult planBraking(const FlatState& start, double max_distance, const BrakingOptions& options = {});

}  // namespace real
