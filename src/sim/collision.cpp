#include "real/sim/collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include "real/core/error.hpp"

namespace real::sim {

void CollisionOptions::validate() const {
  real::detail::requirePositive(radius, "CollisionOptions.radius");
  real::detail::requirePositive(max_step, "CollisionOptions.max_step");
}

struct CollisionChecker::Impl {
  CollisionOptions options;
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> mesh;  // null for an empty world

  bool collides(const fcl::CollisionGeometryd& shape, const fcl::Transform3d& T_WS) const {
    if (!mesh) return false;
    fcl::CollisionRequestd request;  // one contact is enough to know
    fcl::CollisionResultd result;
    fcl::collide(mesh.get(), fcl::Transform3d::Identity(), &shape, T_WS, request, result);
    return result.isCollision();
  }
};

CollisionChecker::CollisionChecker(const World& world, const CollisionOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->options = options;
  const auto n_vertices = static_cast<int>(world.vertices.size());
  for (std::size_t i = 0; i < world.vertices.size(); ++i) {
    real::detail::requireFinite(world.vertices[i], "World vertex " + std::to_string(i));
  }
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(world.triangles.size());
  for (std::size_t i = 0; i < world.triangles.size(); ++i) {
    const Eigen::Vector3i& t = world.triangles[i];
    real::detail::require((t.array() >= 0).all() && (t.array() < n_vertices).all(),
                    "World triangle " + std::to_string(i) + " indexes a missing vertex: " +
                        real::detail::toString(t));
    triangles.emplace_back(t(0), t(1), t(2));
  }
  if (triangles.empty()) return;
  impl_->mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  impl_->mesh->beginModel(static_cast<int>(triangles.size()), n_vertices);
  impl_->mesh->addSubModel(world.vertices, triangles);
  impl_->mesh->endModel();
  impl_->mesh->computeLocalAABB();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

const CollisionOptions& CollisionChecker::options() const { return impl_->options; }

bool CollisionChecker::sphereCollides(const Vec3& c_W, double radius) const {
  real::detail::requireFinite(c_W, "sphereCollides c_W");
  real::detail::requireNonNegative(radius, "sphereCollides radius");
  fcl::Transform3d T_WS = fcl::Transform3d::Identity();
  T_WS.translation() = c_W;
  return impl_->collides(fcl::Sphered(radius), T_WS);
}

bool CollisionChecker::capsuleCollides(const Vec3& a_W, const Vec3& b_W, double radius) const {
  real::detail::requireFinite(a_W, "capsuleCollides a_W");
  real::detail::requireFinite(b_W, "capsuleCollides b_W");
  real::detail::requireNonNegative(radius, "capsuleCollides radius");
  const Vec3 d = b_W - a_W;
  const double length = d.norm();
  if (length == 0.0) return sphereCollides(a_W, radius);
  // FCL's capsule lies along its local z axis, centred at the origin.
  fcl::Transform3d T_WS = fcl::Transform3d::Identity();
  T_WS.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d / length).toRotationMatrix();
  T_WS.translation() = 0.5 * (a_W + b_W);
  return impl_->collides(fcl::Capsuled(radius, length), T_WS);
}

double CollisionChecker::distance(const Vec3& c_W) const {
  real::detail::requireFinite(c_W, "distance c_W");
  if (!impl_->mesh) return std::numeric_limits<double>::infinity();
  if (sphereCollides(c_W, 0.0)) return 0.0;
  fcl::Transform3d T_WS = fcl::Transform3d::Identity();
  T_WS.translation() = c_W;
  const fcl::Sphered point(0.0);
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(impl_->mesh.get(), fcl::Transform3d::Identity(), &point, T_WS, request, result);
  return std::max(0.0, result.min_distance);
}

bool CollisionChecker::lineOfSight(const Vec3& a_W, const Vec3& b_W) const {
  // A capsule of negligible radius is the segment; 1e-9 m keeps GJK away from a degenerate shape.
  return !capsuleCollides(a_W, b_W, 1e-9);
}

PathCheckResult CollisionChecker::checkPath(const std::vector<Vec3>& path_W,
                                            const std::vector<double>& times) const {
  real::detail::require(path_W.size() == times.size(),
                  "checkPath: path_W has " + std::to_string(path_W.size()) + " positions but times has " +
                      std::to_string(times.size()));
  for (std::size_t i = 0; i < path_W.size(); ++i) {
    real::detail::requireFinite(path_W[i], "checkPath path_W[" + std::to_string(i) + "]");
    real::detail::requireFinite(times[i], "checkPath times[" + std::to_string(i) + "]");
    real::detail::require(i == 0 || times[i] >= times[i - 1],
                    "checkPath times must not decrease, got " + real::detail::toString(times[i - (i > 0)]) +
                        " then " + real::detail::toString(times[i]) + " at index " + std::to_string(i));
  }
  PathCheckResult result;
  if (path_W.empty()) return result;
  const double r = impl_->options.radius;
  const auto report = [&](std::size_t seg, const Vec3& p, double t) {
    result.status = CollisionStatus::Collision;
    result.segment = seg;
    result.p_W = p;
    result.time = t;
    return result;
  };
  if (sphereCollides(path_W.front(), r)) return report(0, path_W.front(), times.front());
  for (std::size_t i = 0; i + 1 < path_W.size(); ++i) {
    const Vec3& a = path_W[i];
    const Vec3 d = path_W[i + 1] - a;
    const int pieces = std::max(1, static_cast<int>(std::ceil(d.norm() / impl_->options.max_step)));
    for (int k = 0; k < pieces; ++k) {
      const double s0 = static_cast<double>(k) / pieces, s1 = static_cast<double>(k + 1) / pieces;
      const Vec3 p0 = a + s0 * d;
      if (!capsuleCollides(p0, a + s1 * d, r)) continue;
      // The capsule p0 -> p0 + u (p1 - p0) grows with u, so "collides" is monotone in u and
      // bisection finds the first touching position; 50 halvings reach below 1e-15 of a step.
      double lo = s0, hi = s1;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        (capsuleCollides(p0, a + mid * d, r) ? hi : lo) = mid;
      }
      return report(i, a + hi * d, times[i] + hi * (times[i + 1] - times[i]));
    }
  }
  return result;
}

}  // namespace real::sim
