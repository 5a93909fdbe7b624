#pragma once

// Scripted true flights shared by the simulator's tests (poses sampled at a fixed time step).

#include <cmath>
#include <vector>

#include "real/sim/pose_graph_optimizer.hpp"

namespace real::sim::test {

struct TimedTruth {
  double t = 0.0;
  Pose4 pose;
};

/// The drift model's reference flight (docs/simulation.md): a lawnmower over a 24 x 22 m area,
/// 12 lines of 24 m, 2 m apart, at 1.5 m/s and 1 m height, heading along each line, U-turning
/// in place of the 2 m side step, with a yaw scan of 0.6 sin(0.5 t) rad on top. 310 m of
/// flight and ~103 rad of yaw turned: the motion of an exploration flight of the paper's scale.
inline std::vector<TimedTruth> lawnmowerFlight(double h = 0.1) {
  constexpr double kPi = 3.14159265358979323846;
  const double v = 1.5;
  std::vector<TimedTruth> out;
  double t = 0.0;
  for (int line = 0; line < 12; ++line) {
    const double y = 2.0 * line;
    const bool forward = line % 2 == 0;
    const double heading = forward ? 0.0 : kPi;
    for (double s = 0.0; s < 24.0; s += v * h) {
      out.push_back({t, Pose4{Vec3(forward ? s : 24.0 - s, y, 1.0), wrapAngle(heading + 0.6 * std::sin(0.5 * t))}});
      t += h;
    }
    if (line == 11) break;
    for (double s = 0.0; s < 2.0; s += v * h) {
      out.push_back({t, Pose4{Vec3(forward ? 24.0 : 0.0, y + s, 1.0), wrapAngle(heading + kPi * s / 2.0)}});
      t += h;
    }
  }
  return out;
}

/// `laps` laps of a square of side `side` [m] from the origin (counter-clockwise, at 1 m
/// height), heading along each side, at `v` [m/s]; poses every `h` [s]. Corners turn in place
/// over 1 s.
inline std::vector<TimedTruth> squareFlight(double side, double laps, double v = 1.5, double h = 0.1) {
  constexpr double kPi = 3.14159265358979323846;
  std::vector<TimedTruth> out;
  const Vec3 corner[4] = {Vec3(0, 0, 1), Vec3(side, 0, 1), Vec3(side, side, 1), Vec3(0, side, 1)};
  double t = 0.0;
  const int sides = static_cast<int>(std::round(4.0 * laps));
  for (int k = 0; k < sides; ++k) {
    const Vec3 a = corner[k % 4], b = corner[(k + 1) % 4];
    const double heading = wrapAngle(kPi / 2 * (k % 4));
    for (double s = 0.0; s < side; s += v * h) {
      out.push_back({t, Pose4{a + (b - a) * (s / side), heading}});
      t += h;
    }
    for (double f = 0.0; f < 1.0; f += h) {
      out.push_back({t, Pose4{b, wrapAngle(heading + kPi / 2 * f)}});
      t += h;
    }
  }
  return out;
}

}  // namespace real::sim::test
