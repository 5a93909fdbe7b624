#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "real/core/types.hpp"
#include "real/sim/world.hpp"

namespace real::sim {

/// Options of the ground-truth collision check (docs/simulation.md).
struct CollisionOptions {
  /// [m] radius of the vehicle's physical body sphere. The planner plans with its own (usually
  /// larger) radius; the simulator crashes the vehicle only when this sphere touches the world.
  double radius = 0.3;
  /// [m] longest distance between two consecutive checked positions of the flown path. The
  /// check is a swept sphere (capsule) between consecutive positions, so no wall can be
  /// tunnelled whatever the step; the step only bounds how far the checked polyline strays from
  /// the curved path (a chord of length s of a curve with radius of curvature rho strays by
  /// s^2 / (8 rho): 0.05 m and rho >= 0.5 m give <= 0.6 mm).
  double max_step = 0.05;

  /// Throws real::Error naming the first bad field.
  void validate() const;
};

/// Outcome of checking a flown path.
enum class CollisionStatus {
  Clear,     ///< the body sphere never touched the world
  Collision  ///< the body touched the world: the run ends as a crash
};

/// Result of CollisionChecker::checkPath.
struct PathCheckResult {
  CollisionStatus status = CollisionStatus::Clear;
  std::size_t segment = 0;     ///< index i of the first colliding segment path[i] -> path[i + 1]
  Vec3 p_W = Vec3::Zero();     ///< [m] first checked position on that segment that collides
  double time = 0.0;           ///< [s] time of p_W, interpolated from the given times
};

/// Exact collision queries of a sphere, capsule or segment against a World's triangles, with
/// FCL (BVHModel<OBBRSS> of the triangle soup). "Touching" counts as colliding: a sphere whose
/// centre is exactly `radius` from a triangle collides.
class CollisionChecker {
 public:
  /// Builds the bounding-volume hierarchy of `world`'s triangles (copied; the world may go).
  /// An empty world is allowed: nothing ever collides.
  explicit CollisionChecker(const World& world, const CollisionOptions& options = {});
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  const CollisionOptions& options() const;

  /// Does the closed ball of `radius` [m] around c_W touch a triangle?
  bool sphereCollides(const Vec3& c_W, double radius) const;
  /// Does the closed capsule of `radius` [m] around the segment a_W -> b_W touch a triangle?
  /// (The volume swept by a sphere moving along the segment.) a_W == b_W is a sphere.
  bool capsuleCollides(const Vec3& a_W, const Vec3& b_W, double radius) const;
  /// [m] distance from c_W to the nearest triangle (0 on a surface); +inf in an empty world.
  double distance(const Vec3& c_W) const;
  /// True when no triangle crosses or touches the segment a_W -> b_W (a camera at a_W sees b_W).
  bool lineOfSight(const Vec3& a_W, const Vec3& b_W) const;

  /// Checks the flown path (positions at `times`, same length, times non-decreasing) with the
  /// body sphere of options().radius, swept along each segment; segments longer than
  /// options().max_step are split. Reports the first collision.
  PathCheckResult checkPath(const std::vector<Vec3>& path_W, const std::vector<double>& times) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace real::sim
