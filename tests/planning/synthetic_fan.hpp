#pragma once
// A hand-made two-step fan in the shape of the Peacock bank, for planner tests whose expected
// values must be worked out from the geometry. Each step is a quadratic Bezier curve, so its
// points and arc length are known in closed form: straight steps (control point at the middle)
// for hand-computed scenarios, curved ones (start tangent along the current heading) for
// property tests.

#include <cmath>
#include <vector>

#include <real/planning/local_planner.hpp>

namespace real::test {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Quadratic Bezier c(t) = (1-t)^2 a + 2t(1-t) m + t^2 b, t in [0, 1].
struct Bezier {
  Vec3 a, m, b;
  Vec3 at(double t) const { return (1 - t) * (1 - t) * a + 2 * t * (1 - t) * m + t * t * b; }
  /// |c'(t)| = |2(1-t)(m-a) + 2t(b-m)| is convex in t, so its maximum is at an end.
  double maxSpeed() const { return 2.0 * std::max((m - a).norm(), (b - m).norm()); }
  Vec3 endTangent() const { return (b - m).normalized(); }
};

struct FanSpec {
  Vec3 p0_W = Vec3(1.5, 0.0, 1.5);         ///< [m] current position; heading is +x
  std::vector<double> pitches = {0.0};     ///< [rad] θ_i
  std::vector<double> yaws = {-45 * kDeg, 0.0, 45 * kDeg};         ///< [rad] ψ_j
  std::vector<double> second_yaws = {-45 * kDeg, 0.0, 45 * kDeg};  ///< [rad] ψ̄_b, relative
  double length = 2.5;  ///< [m] ℓ_traj of each step
  int intervals = 25;   ///< sample intervals per step (uniform in t)
  bool curved = false;  ///< false: straight steps
};

struct Fan {
  PeacockSamples samples;
  std::vector<Bezier> first;   ///< linear index i * yaws + j
  std::vector<Bezier> second;  ///< (i * yaws + j) * second_yaws + b
};

inline Vec3 direction(double pitch, double yaw) {
  return Vec3(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
}

inline std::vector<Vec3> sample(const Bezier& c, int intervals) {
  std::vector<Vec3> out;
  for (int k = 0; k <= intervals; ++k) out.push_back(c.at(static_cast<double>(k) / intervals));
  return out;
}

/// Second steps are level (eq. 4 gives them a yaw only), at ψ̄_b relative to the heading at the
/// first step's end.
inline Fan makeFan(const FanSpec& s) {
  Fan fan;
  PeacockSamples& out = fan.samples;
  out.pitch_count = static_cast<int>(s.pitches.size());
  out.yaw_count = static_cast<int>(s.yaws.size());
  out.second_count = static_cast<int>(s.second_yaws.size());
  double max_speed = 0.0;
  const auto bezier = [&](const Vec3& a, const Vec3& tangent, const Vec3& b) {
    const Vec3 m = s.curved ? Vec3(a + 0.5 * s.length * tangent) : Vec3(0.5 * (a + b));
    return Bezier{a, m, b};
  };
  for (double pitch : s.pitches) {
    for (double yaw : s.yaws) {
      const Bezier c = bezier(s.p0_W, Vec3::UnitX(), s.p0_W + s.length * direction(pitch, yaw));
      max_speed = std::max(max_speed, c.maxSpeed());
      fan.first.push_back(c);
      const Vec3 t = c.endTangent();
      const double end_heading = std::atan2(t.y(), t.x());
      out.first.push_back(FirstStepSamples{sample(c, s.intervals), end_heading, 0.0});
      for (double rel : s.second_yaws) {
        const Vec3 d = direction(0.0, end_heading + rel);
        const Vec3 level_t = Vec3(t.x(), t.y(), 0.0).normalized();
        const Bezier c2 = bezier(c.b, level_t, c.b + s.length * d);
        max_speed = std::max(max_speed, c2.maxSpeed());
        fan.second.push_back(c2);
        out.second_points_W.push_back(sample(c2, s.intervals));
      }
    }
  }
  // Arc length between samples <= max speed * (1 / intervals); the nearer sample is within
  // half of it along the arc.
  out.sample_reach = 0.5 * max_speed / s.intervals;
  return fan;
}

}  // namespace real::test
