#pragma once

#include <cmath>

#include <Eigen/Core>

#include "real/core/error.hpp"

namespace real {

using Vec3 = Eigen::Vector3d;

/// An axis-aligned box, e.g. the exploration volume V of section III. Both corners included.
struct Aabb {
  Vec3 min = Vec3::Zero();  ///< [m] lower corner
  Vec3 max = Vec3::Zero();  ///< [m] upper corner

  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  Vec3 size() const { return max - min; }
  double volume() const { return size().prod(); }

  /// Throws real::Error naming `what` unless both corners are finite and min < max on every axis.
  void validate(const std::string& what = "Aabb") const {
    detail::requireFinite(min, what + ".min");
    detail::requireFinite(max, what + ".max");
    if (!((max.array() > min.array()).all())) {
      throw Error(what + ".max must exceed .min on every axis, got min " + detail::toString(min) +
                  " max " + detail::toString(max));
    }
  }
};

/// The flat-output state of a multirotor: position and its derivatives, yaw and yaw rate.
/// Everything in the world frame W.
struct FlatState {
  Vec3 p_W = Vec3::Zero();  ///< [m] position
  Vec3 v_W = Vec3::Zero();  ///< [m/s] velocity
  Vec3 a_W = Vec3::Zero();  ///< [m/s^2] acceleration
  Vec3 j_W = Vec3::Zero();  ///< [m/s^3] jerk
  double yaw = 0.0;         ///< [rad] heading psi about +z
  double yaw_rate = 0.0;    ///< [rad/s]
  double time = 0.0;        ///< [s] the host's clock

  /// Throws real::Error naming the first non-finite field.
  void validate(const std::string& what = "FlatState") const {
    detail::requireFinite(p_W, what + ".p_W");
    detail::requireFinite(v_W, what + ".v_W");
    detail::requireFinite(a_W, what + ".a_W");
    detail::requireFinite(j_W, what + ".j_W");
    detail::requireFinite(yaw, what + ".yaw");
    detail::requireFinite(yaw_rate, what + ".yaw_rate");
    detail::requireFinite(time, what + ".time");
  }
};

/// Whether a state is (numerically) at rest: |v| < 1 mm/s, |a| < 1 mm/s^2 and |j| < 1 cm/s^3.
/// The one at-rest test of the library: a plan from such a state may turn in place or hover,
/// and a trajectory that starts there needs no brake.
inline bool isAtRest(const FlatState& s) {
  return s.v_W.norm() < 1e-3 && s.a_W.norm() < 1e-3 && s.j_W.norm() < 1e-2;
}

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace real
