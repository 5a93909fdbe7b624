#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "real/sim/pose_graph_optimizer.hpp"

using real::Vec3;
using real::sim::Pose4;
using real::sim::PoseGraphEdge;

namespace {

// Reference: the same whitened residuals, minimised by plain dense Gauss–Newton with central
// finite-difference Jacobians (an independent solver of the same cost).
Eigen::VectorXd residuals(const Eigen::VectorXd& x, const std::vector<PoseGraphEdge>& edges) {
  Eigen::VectorXd r(4 * edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto& ed = edges[e];
    const Pose4 a{x.segment<3>(4 * ed.from), x(4 * ed.from + 3)};
    const Pose4 b{x.segment<3>(4 * ed.to), x(4 * ed.to + 3)};
    const double c = std::cos(a.yaw), s = std::sin(a.yaw);
    const Vec3 d = b.p_W - a.p_W;
    const Vec3 dp(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
    r.segment<3>(4 * e) = (dp - ed.T_from_to.p_W) / ed.sigma_p;
    r(4 * e + 3) = real::wrapAngle(b.yaw - a.yaw - ed.T_from_to.yaw) / ed.sigma_yaw;
  }
  return r;
}

std::vector<Pose4> denseGaussNewton(std::vector<Pose4> poses, const std::vector<PoseGraphEdge>& edges,
                                    std::size_t fixed) {
  const int n = static_cast<int>(poses.size());
  Eigen::VectorXd x(4 * n);
  for (int i = 0; i < n; ++i) x.segment<4>(4 * i) << poses[i].p_W, poses[i].yaw;
  for (int it = 0; it < 50; ++it) {
    const Eigen::VectorXd r = residuals(x, edges);
    Eigen::MatrixXd J(r.size(), 4 * n);
    for (int k = 0; k < 4 * n; ++k) {
      Eigen::VectorXd xp = x, xm = x;
      xp(k) += 1e-6;
      xm(k) -= 1e-6;
      J.col(k) = (residuals(xp, edges) - residuals(xm, edges)) / 2e-6;
    }
    J.middleCols(4 * static_cast<int>(fixed), 4).setZero();
    Eigen::MatrixXd H = J.transpose() * J;
    H.block(4 * fixed, 4 * fixed, 4, 4) += Eigen::Matrix4d::Identity();  // gauge: dx = 0 there
    x -= H.ldlt().solve(J.transpose() * r);
  }
  for (int i = 0; i < n; ++i) poses[i] = Pose4{x.segment<3>(4 * i), real::wrapAngle(x(4 * i + 3))};
  return poses;
}

}  // namespace

TEST_CASE("relativePose and composePose are inverse", "[sim][pose_graph]") {
  const Pose4 a{Vec3(1, -2, 0.5), 2.9}, b{Vec3(-3, 4, 1.5), -2.8};
  const Pose4 rel = real::sim::relativePose(a, b);
  const Pose4 back = real::sim::composePose(a, rel);
  CHECK((back.p_W - b.p_W).norm() < 1e-12);
  CHECK(std::abs(real::wrapAngle(back.yaw - b.yaw)) < 1e-12);
  CHECK(rel.p_W.norm() == Approx((b.p_W - a.p_W).norm()).epsilon(1e-12));  // a rotation keeps length
  CHECK(rel.yaw == Approx(real::wrapAngle(-2.8 - 2.9)).epsilon(1e-12));  // wraps across +-pi
}

TEST_CASE("A consistent pose graph is solved back to the truth", "[sim][pose_graph]") {
  // A loop of 12 poses around a square, yaws crossing +-pi; exact odometry and one loop edge.
  std::vector<Pose4> truth;
  for (int i = 0; i < 12; ++i) {
    const double a = 2.0 * M_PI * i / 12.0;
    truth.push_back(Pose4{Vec3(5 * std::cos(a), 5 * std::sin(a), 0.1 * i), real::wrapAngle(a + M_PI / 2 + 2.5)});
  }
  std::vector<PoseGraphEdge> edges;
  for (std::size_t i = 0; i + 1 < truth.size(); ++i) {
    edges.push_back({i, i + 1, real::sim::relativePose(truth[i], truth[i + 1]), 0.1, 0.01});
  }
  edges.push_back({11, 0, real::sim::relativePose(truth[11], truth[0]), 0.05, 0.005});
  std::vector<Pose4> start = truth;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 0.3);
  for (std::size_t i = 1; i < start.size(); ++i) {
    start[i].p_W += Vec3(n(rng), n(rng), n(rng));
    start[i].yaw = real::wrapAngle(start[i].yaw + 0.2 * n(rng));
  }
  const auto result = real::sim::optimizePoseGraph(start, edges, 0);
  CHECK(result.status == real::sim::PoseGraphStatus::Converged);
  CHECK(result.initial_cost > 1.0);
  CHECK(result.final_cost < 1e-12);  // consistent edges: the optimum has zero cost
  for (std::size_t i = 0; i < truth.size(); ++i) {
    // 1e-6: the cost at 1e-12 means residuals ~1e-6 sigma, i.e. ~1e-7 m.
    CHECK((result.poses[i].p_W - truth[i].p_W).norm() < 1e-6);
    CHECK(std::abs(real::wrapAngle(result.poses[i].yaw - truth[i].yaw)) < 1e-6);
  }
  CHECK(result.poses[0].p_W == start[0].p_W);  // the fixed node does not move
}

TEST_CASE("Pose graph with inconsistent edges matches a dense Gauss-Newton reference", "[sim][pose_graph]") {
  // Drifted odometry around a 6-node loop plus two loop edges with their own noise: the optimum
  // is a compromise that only a correct weighted least-squares solve reproduces.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Pose4> truth;
  for (int i = 0; i < 6; ++i) truth.push_back(Pose4{Vec3(3.0 * i, (i % 2) * 2.0, 0.3 * i), 0.4 * i - 1.0});
  std::vector<PoseGraphEdge> edges;
  const auto noisy = [&](std::size_t a, std::size_t b, double sp, double sy) {
    Pose4 m = real::sim::relativePose(truth[a], truth[b]);
    m.p_W += sp * Vec3(n(rng), n(rng), n(rng));
    m.yaw += sy * n(rng);
    edges.push_back({a, b, m, sp, sy});
  };
  for (std::size_t i = 0; i + 1 < truth.size(); ++i) noisy(i, i + 1, 0.2, 0.05);
  noisy(5, 0, 0.05, 0.01);
  noisy(4, 1, 0.05, 0.01);
  std::vector<Pose4> start{truth[0]};
  for (std::size_t i = 0; i + 1 < truth.size(); ++i) start.push_back(real::sim::composePose(start[i], edges[i].T_from_to));
  const auto result = real::sim::optimizePoseGraph(start, edges, 0);
  const auto reference = denseGaussNewton(start, edges, 0);
  REQUIRE(result.final_cost < result.initial_cost);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    // 1e-6: both solvers converge to the same minimum; finite-difference Jacobians (step 1e-6)
    // only slow the reference's convergence, they do not move its fixed point.
    CHECK((result.poses[i].p_W - reference[i].p_W).norm() < 1e-6);
    CHECK(std::abs(real::wrapAngle(result.poses[i].yaw - reference[i].yaw)) < 1e-6);
  }
}

TEST_CASE("Pose graph rejects malformed graphs", "[sim][pose_graph]") {
  const std::vector<Pose4> nodes(3);
  REQUIRE_THROWS_WITH(real::sim::optimizePoseGraph(nodes, {{0, 5, Pose4{}, 0.1, 0.1}}, 0),
                      "optimizePoseGraph edge 0 joins 0 -> 5 but the graph has 3 nodes");
  REQUIRE_THROWS_WITH(real::sim::optimizePoseGraph(nodes, {{1, 1, Pose4{}, 0.1, 0.1}}, 0),
                      "optimizePoseGraph edge 0 joins node 1 to itself");
  REQUIRE_THROWS_WITH(real::sim::optimizePoseGraph(nodes, {{0, 1, Pose4{}, 0.0, 0.1}}, 0),
                      "optimizePoseGraph edge 0 sigma_p must be > 0, got 0");
  REQUIRE_THROWS_WITH(real::sim::optimizePoseGraph(nodes, {}, 3),
                      "optimizePoseGraph: fixed node 3 out of range, graph has 3 nodes");
  std::vector<Pose4> bad = nodes;
  bad[2].yaw = NAN;
  REQUIRE_THROWS_WITH(real::sim::optimizePoseGraph(bad, {}, 0),
                      "optimizePoseGraph node 2.yaw must be finite, got nan");
  real::sim::PoseGraphOptions options;
  options.max_iterations = 0;
  REQUIRE_THROWS_WITH(real::sim::optimizePoseGraph(nodes, {}, 0, options),
                      "PoseGraphOptions.max_iterations must be >= 1, got 0");
}
