#pragma once

#include <cstdint>
#include <memory>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "real/map/depth_image.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// The first surface a ray meets.
struct RayHit {
  bool hit = false;            ///< false: nothing within the distance asked for
  double distance = 0.0;       ///< [m] from the origin along the unit direction
  Vec3 p_W = Vec3::Zero();     ///< [m] the point hit
  std::size_t triangle = 0;    ///< index into World::triangles
};

/// Ray casting against a World's triangles with Intel Embree 3 (docs/dependencies.md says why).
/// The acceleration structure (a BVH in robust mode, so rays through shared edges of adjacent
/// triangles never slip through) is built once, from a copy of the triangles: the World need
/// not outlive the caster. Copies share the same immutable scene; queries are const and
/// thread-safe.
class RayCaster {
 public:
  /// Builds the scene. Throws real::Error when the world has no triangles or Embree fails.
  explicit RayCaster(const World& world);

  /// First hit along `direction_W` (any length, normalised here) from `origin_W` within
  /// `max_distance` [m]. Throws real::Error on a non-finite origin, a zero or non-finite
  /// direction or a negative max_distance.
  RayHit raycast(const Vec3& origin_W, const Vec3& direction_W, double max_distance) const;

  /// True when the open segment from `a_W` to `b_W` meets no surface (line of sight).
  bool lineOfSight(const Vec3& a_W, const Vec3& b_W) const;

  /// The triangles the scene was built from.
  std::size_t triangleCount() const;

 private:
  friend class DepthCamera;
  struct Scene;  // Embree device and scene (defined in the source file)
  std::shared_ptr<const Scene> scene_;
};

/// Options of the simulated depth camera.
struct DepthCameraOptions {
  /// The paper's camera (Table I: 90 x 67.5 deg field of view, r_max = 6 m for the small
  /// map) at 160 x 120 px: 19,200 rays a frame keep a 10 Hz simulation far faster than real
  /// time, and at 6 m a pixel spans 5 cm, finer than the 0.3 m map voxels it is integrated into.
  PinholeCamera camera = PinholeCamera::fromFov(90.0 * 3.14159265358979323846 / 180.0,
                                                67.5 * 3.14159265358979323846 / 180.0, 160, 120, 6.0);
  double noise_sigma = 0.0;            ///< [m] depth noise sigma at zero depth (0: exact depths)
  double noise_sigma_quadratic = 0.0;  ///< [1/m] growth of sigma with depth d: sigma0 + k d^2 (stereo-like)
  std::uint64_t seed = 1;              ///< seed of the depth noise

  /// Throws real::Error naming the first invalid field and its value.
  void validate() const;
};

/// A pinhole depth camera rendering a World: one ray per pixel centre (PinholeCamera::ray),
/// cast from the optical centre; each pixel holds the depth along the optical axis (C's z) of
/// the first surface, not the ray length. A surface farther than camera.max_range along the
/// ray (Euclidean distance from the optical centre, what a range sensor limits) is no return
/// (NaN). Optional Gaussian noise, sigma = noise_sigma + noise_sigma_quadratic * d^2, is added
/// to each returned depth (a noisy depth that falls to <= 0 becomes no return). The noise
/// stream is seeded: the same options and the same sequence of render() calls give the same
/// images.
class DepthCamera {
 public:
  /// Builds a RayCaster for `world` (once) and validates the options (real::Error).
  DepthCamera(const World& world, DepthCameraOptions options = {});
  /// Shares an existing caster (its scene is not rebuilt).
  DepthCamera(RayCaster caster, DepthCameraOptions options = {});

  /// Renders the frame seen from T_WC (the optical frame in the world, e.g. from
  /// real::cameraPoseFromBody). Throws real::Error on a non-finite or non-rigid pose.
  DepthImage render(const Eigen::Isometry3d& T_WC);

  const DepthCameraOptions& options() const { return options_; }
  const RayCaster& rayCaster() const { return caster_; }

 private:
  RayCaster caster_;
  DepthCameraOptions options_;
  std::mt19937_64 rng_;
};

}  // namespace real::sim
