#pragma once
// What fuzz_explorer and fuzz_integrate read from their bytes (ByteReader), in one place so that
// make_seeds writes the same layout. Values meant to be sensible are drawn from ranges; values
// meant to be hostile are raw floats.

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "fuzz_bytes.hpp"
#include "real/explorer.hpp"
#include "toy_host.hpp"

namespace real::fuzz {

/// Three values in the order written (the arguments of one call have no order of evaluation).
template <typename Read>
Vec3 vec3(Read&& read) {
  const double x = read();
  const double y = read();
  const double z = read();
  return Vec3(x, y, z);
}

/// A room, its boxes, Explorer options and a start state.
struct ExplorerSession {
  ExplorerOptions options;
  std::vector<test::Box> boxes;
  FlatState start;
};

/// The header of a fuzz_explorer input: every option within a range wide enough to be
/// interesting and narrow enough that a plan() stays in milliseconds.
inline ExplorerSession readExplorerSession(ByteReader& in) {
  ExplorerSession s;
  ExplorerOptions& o = s.options;
  const double sx = in.range(3.0, 12.0);
  const double sy = in.range(3.0, 12.0);
  const Vec3 size(sx, sy, in.range(2.0, 4.0));
  o.bounds = Aabb{Vec3::Zero(), size};
  const int boxes = in.pick(5);
  for (int i = 0; i < boxes; ++i) {
    const Vec3 lo = vec3([&, axis = 0]() mutable { return in.range(0.0, size(axis++)); });
    const Vec3 extent = vec3([&] { return in.range(0.2, 4.0); });
    s.boxes.push_back(test::Box{lo, lo + extent});
  }
  o.v_max = in.range(0.3, 3.0);
  o.yaw_rate_max = in.range(0.3, 3.0);
  o.vehicle_radius = in.range(0.15, 0.6);
  o.max_range = in.range(2.0, 8.0);
  o.trajectory_length = in.range(1.0, 3.5);
  o.resolution = in.range(0.15, 0.5);
  const std::uint8_t flags = in.u8();
  o.loop_closing = flags & 1;
  o.return_home = flags & 2;
  o.map.insertion = (flags & 4) ? InsertionMode::Exact : InsertionMode::Downsampled;
  o.map.clear_no_return = flags & 8;
  o.reanchor.enabled = flags & 16;
  o.dormant_frontier.enabled = flags & 32;
  if (flags & 64) o.startup.free_radius = in.range(0.0, 1.5);
  if (flags & 128) {  // the options beyond the paper that are off by default, on together
    o.slow_step_ratio = 0.5;
    o.slow_step_at_rest = true;
    o.recovery.turn_min_frontier = 5;
    o.flight.turn_while_braking = true;
    o.recovery.approach_frontier = true;
  }
  o.replan_fraction = in.range(0.2, 1.0);
  o.cruise_after_step = in.range(0.0, 0.5);
  const int width = 8 + in.pick(41);
  const int height = 6 + in.pick(31);
  const double h_fov = in.range(0.5, 2.2);
  o.camera = PinholeCamera::fromFov(h_fov, in.range(0.4, 1.8), width, height, 6.0);
  o.peacock.pitch_samples = 1 + in.pick(6);
  o.peacock.yaw_samples = 1 + in.pick(9);
  o.peacock.second_yaw_samples = 1 + in.pick(6);
  o.min_cluster_size = 1 + in.pick(20);
  s.start.p_W = vec3([&, axis = 0]() mutable { return in.range(0.0, size(axis++)); });
  s.start.yaw = in.range(-3.2, 3.2);
  return s;
}

/// `s` moved by up to 1 m, with a velocity of up to 2 v_max, acceleration up to 10 m/s^2 and
/// jerk up to 50 m/s^3 in any direction, and any yaw: an estimator correction or a tracking
/// error. One state in eight is wild instead, at most one per input (`wild_left`): each of
/// speed, yaw rate, acceleration and jerk up to 1.25 times its ExplorerOptions::state_limits
/// bound, so plan() is fed states on both sides of the limits (refused by name beyond them, its
/// memory bounded within them; a plan near the limits takes seconds under ASan, so one per input
/// keeps an input within the fuzzer's timeout).
inline FlatState perturbedState(ByteReader& in, FlatState s, const real::ExplorerOptions& o, bool& wild_left) {
  const auto vec = [&in](double r) { return vec3([&] { return in.range(-r, r); }); };
  // A direction times a magnitude, so the norm (what the limits bound) spans [0, r].
  const auto wild = [&in, &vec](double r) {
    Vec3 d = vec(1.0);
    if (d.norm() < 1e-6) d = Vec3::UnitX();
    return Vec3(d.normalized() * in.range(0.0, r));
  };
  s.p_W += vec(1.0);
  s.yaw = in.range(-7.0, 7.0);
  if (in.pick(8) == 0 && wild_left) {
    wild_left = false;
    const real::StateLimitOptions& l = o.state_limits;
    s.v_W = wild(1.25 * l.speed_ratio * o.v_max);
    s.a_W = wild(1.25 * l.max_acceleration);
    s.j_W = wild(1.25 * l.max_jerk);
    s.yaw_rate = in.range(-1.25, 1.25) * l.yaw_rate_ratio * o.yaw_rate_max;
    return s;
  }
  s.v_W = vec(2.0 * o.v_max);
  s.a_W = vec(10.0);
  s.j_W = vec(50.0);
  s.yaw_rate = in.range(-2.0, 2.0);
  return s;
}

/// A float that is usually sensible and sometimes anything: NaN, inf, 1e38, denormals.
inline double hostile(ByteReader& in, double lo, double hi) {
  return in.pick(8) == 0 ? static_cast<double>(in.f32()) : in.range(lo, hi);
}

inline Vec3 arbitraryPoint(ByteReader& in) {
  const double x = hostile(in, -20.0, 20.0);
  const double y = hostile(in, -20.0, 20.0);
  return Vec3(x, y, hostile(in, -5.0, 8.0));
}

/// A camera pose: a rotation from a quaternion, sometimes scaled or sheared (not rigid).
inline Eigen::Isometry3d arbitraryPose(ByteReader& in) {
  const double w = in.range(-1, 1);
  const Vec3 xyz = vec3([&] { return in.range(-1, 1); });
  Eigen::Quaterniond q(w, xyz.x(), xyz.y(), xyz.z());
  if (q.norm() < 1e-3) q = Eigen::Quaterniond::Identity();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  if (in.pick(8) == 0) {
    const int row = in.pick(3);
    const int col = in.pick(3);
    T.linear()(row, col) += hostile(in, -2.0, 2.0);
  }
  T.translation() = arbitraryPoint(in);
  return T;
}

/// A depth image for `cam`: one depth everywhere, a byte per pixel, or raw floats per pixel.
inline DepthImage garbageImage(ByteReader& in, const PinholeCamera& cam) {
  DepthImage img(cam.width, cam.height);
  const int mode = in.pick(3);
  const float constant = static_cast<float>(hostile(in, 0.0, 10.0));
  for (float& d : img.depth) {
    d = mode == 0 ? constant : mode == 1 ? static_cast<float>(in.range(-1.0, 12.0)) : in.f32();
  }
  return img;
}

inline std::vector<Vec3> arbitraryCloud(ByteReader& in) {
  std::vector<Vec3> points(in.pick(64));
  for (Vec3& p : points) p = arbitraryPoint(in);
  return points;
}

/// Up to three corrections of nodes, indices sometimes past the graph's end.
inline std::vector<NodePoseCorrection> corrections(ByteReader& in, std::size_t nodes) {
  std::vector<NodePoseCorrection> out(in.pick(4));
  for (NodePoseCorrection& c : out) {
    c.index = static_cast<std::size_t>(in.pick(static_cast<int>(nodes) + 2));
    c.p_W = arbitraryPoint(in);
    c.yaw = hostile(in, -3.2, 3.2);
  }
  return out;
}

/// No map correction, a rigid shift of every past pose, or one that is not a rigid motion.
inline PastPoseCorrection pastCorrection(ByteReader& in) {
  const int kind = in.pick(3);
  if (kind == 0) return {};
  const Vec3 shift = arbitraryPoint(in) * 0.05;
  const double yaw = in.range(-0.3, 0.3);
  const double scale = kind == 2 ? hostile(in, 0.5, 2.0) : 1.0;
  return [shift, yaw, scale](double, const Eigen::Isometry3d& T_WB) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix() * scale;
    T.translation() = shift;
    return T * T_WB;
  };
}

// ---- Writers of the same layouts, for make_seeds -------------------------------------------

/// The header readExplorerSession reads back as (nearly, quantised to bytes) `s`.
inline void writeExplorerSession(ByteWriter& out, const ExplorerSession& s) {
  const ExplorerOptions& o = s.options;
  const Vec3 size = o.bounds.max;
  out.range(size.x(), 3.0, 12.0);
  out.range(size.y(), 3.0, 12.0);
  out.range(size.z(), 2.0, 4.0);
  out.u8(static_cast<std::uint8_t>(std::min<std::size_t>(s.boxes.size(), 4)));
  for (std::size_t i = 0; i < s.boxes.size() && i < 4; ++i) {
    for (int a = 0; a < 3; ++a) out.range(s.boxes[i].lo(a), 0.0, size(a));
    for (int a = 0; a < 3; ++a) out.range(s.boxes[i].hi(a) - s.boxes[i].lo(a), 0.2, 4.0);
  }
  out.range(o.v_max, 0.3, 3.0);
  out.range(o.yaw_rate_max, 0.3, 3.0);
  out.range(o.vehicle_radius, 0.15, 0.6);
  out.range(o.max_range, 2.0, 8.0);
  out.range(o.trajectory_length, 1.0, 3.5);
  out.range(o.resolution, 0.15, 0.5);
  out.u8(static_cast<std::uint8_t>((o.loop_closing ? 1 : 0) | (o.return_home ? 2 : 0) |
                                   (o.map.insertion == InsertionMode::Exact ? 4 : 0) | (o.map.clear_no_return ? 8 : 0) |
                                   (o.reanchor.enabled ? 16 : 0) | (o.dormant_frontier.enabled ? 32 : 0) |
                                   (o.startup.free_radius ? 64 : 0)));
  if (o.startup.free_radius) out.range(*o.startup.free_radius, 0.0, 1.5);
  out.range(o.replan_fraction, 0.2, 1.0);
  out.range(o.cruise_after_step, 0.0, 0.5);
  out.u8(static_cast<std::uint8_t>(o.camera.width - 8));
  out.u8(static_cast<std::uint8_t>(o.camera.height - 6));
  out.range(o.camera.horizontalFov(), 0.5, 2.2);
  out.range(o.camera.verticalFov(), 0.4, 1.8);
  out.u8(static_cast<std::uint8_t>(o.peacock.pitch_samples - 1));
  out.u8(static_cast<std::uint8_t>(o.peacock.yaw_samples - 1));
  out.u8(static_cast<std::uint8_t>(o.peacock.second_yaw_samples - 1));
  out.u8(static_cast<std::uint8_t>(o.min_cluster_size - 1));
  for (int a = 0; a < 3; ++a) out.range(s.start.p_W(a), 0.0, size(a));
  out.range(s.start.yaw, -3.2, 3.2);
}

/// A point arbitraryPoint reads back (within range quantisation).
inline void writePoint(ByteWriter& out, const Vec3& p) {
  const double lo[3] = {-20.0, -20.0, -5.0}, hi[3] = {20.0, 20.0, 8.0};
  for (int a = 0; a < 3; ++a) {
    out.u8(1);  // not 0 mod 8: a value from the range
    out.range(p(a), lo[a], hi[a]);
  }
}

/// A rigid pose arbitraryPose reads back (within quantisation).
inline void writePose(ByteWriter& out, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  out.range(q.w(), -1, 1);
  out.range(q.x(), -1, 1);
  out.range(q.y(), -1, 1);
  out.range(q.z(), -1, 1);
  out.u8(1);  // rigid
  writePoint(out, T.translation());
}

/// A depth image garbageImage reads back exactly (raw floats per pixel).
inline void writeImage(ByteWriter& out, const DepthImage& image) {
  out.u8(2);
  out.u8(1);
  out.u8(0);  // the unused constant
  for (const float d : image.depth) out.f32(d);
}

}  // namespace real::fuzz
