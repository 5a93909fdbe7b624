#include "real/sim/pose_graph_optimizer.hpp"

#include <array>
#include <cmath>
#include <string>

#include <ceres/ceres.h>

#include "real/core/error.hpp"

namespace real::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Wraps to [-pi, pi); written once for double and ceres::Jet (floor has zero derivative).
template <typename T>
T wrapResidual(const T& a) {
  using std::floor;
  return a - T(2.0 * kPi) * floor((a + T(kPi)) / T(2.0 * kPi));
}

struct RelativePoseResidual {
  RelativePoseResidual(const Pose4& measured, double sigma_p, double sigma_yaw)
      : dp(measured.p_W), dyaw(measured.yaw), inv_sigma_p(1.0 / sigma_p), inv_sigma_yaw(1.0 / sigma_yaw) {}

  template <typename T>
  bool operator()(const T* from, const T* to, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(from[3]), s = sin(from[3]);
    const T dx = to[0] - from[0], dy = to[1] - from[1], dz = to[2] - from[2];
    residual[0] = (c * dx + s * dy - T(dp.x())) * T(inv_sigma_p);
    residual[1] = (-s * dx + c * dy - T(dp.y())) * T(inv_sigma_p);
    residual[2] = (dz - T(dp.z())) * T(inv_sigma_p);
    residual[3] = wrapResidual(to[3] - from[3] - T(dyaw)) * T(inv_sigma_yaw);
    return true;
  }

  Vec3 dp;
  double dyaw, inv_sigma_p, inv_sigma_yaw;
};

}  // namespace

Pose4 relativePose(const Pose4& a, const Pose4& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const Vec3 d = b.p_W - a.p_W;
  return Pose4{Vec3(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()), wrapAngle(b.yaw - a.yaw)};
}

Pose4 composePose(const Pose4& a, const Pose4& rel) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const Vec3& d = rel.p_W;
  return Pose4{a.p_W + Vec3(c * d.x() - s * d.y(), s * d.x() + c * d.y(), d.z()),
               wrapAngle(a.yaw + rel.yaw)};
}

void PoseGraphOptions::validate() const {
  real::detail::require(max_iterations >= 1,
                  "PoseGraphOptions.max_iterations must be >= 1, got " + std::to_string(max_iterations));
  real::detail::requirePositive(function_tolerance, "PoseGraphOptions.function_tolerance");
}

PoseGraphResult optimizePoseGraph(const std::vector<Pose4>& initial,
                                  const std::vector<PoseGraphEdge>& edges, std::size_t fixed,
                                  const PoseGraphOptions& options) {
  options.validate();
  real::detail::require(fixed < initial.size(), "optimizePoseGraph: fixed node " + std::to_string(fixed) +
                                              " out of range, graph has " +
                                              std::to_string(initial.size()) + " nodes");
  for (std::size_t i = 0; i < initial.size(); ++i) initial[i].validate("optimizePoseGraph node " + std::to_string(i));
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const PoseGraphEdge& edge = edges[e];
    const std::string name = "optimizePoseGraph edge " + std::to_string(e);
    real::detail::require(edge.from < initial.size() && edge.to < initial.size(),
                    name + " joins " + std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                        " but the graph has " + std::to_string(initial.size()) + " nodes");
    real::detail::require(edge.from != edge.to, name + " joins node " + std::to_string(edge.from) + " to itself");
    edge.T_from_to.validate(name + " T_from_to");
    real::detail::requirePositive(edge.sigma_p, name + " sigma_p");
    real::detail::requirePositive(edge.sigma_yaw, name + " sigma_yaw");
  }

  std::vector<std::array<double, 4>> x(initial.size());
  for (std::size_t i = 0; i < initial.size(); ++i) {
    x[i] = {initial[i].p_W.x(), initial[i].p_W.y(), initial[i].p_W.z(), initial[i].yaw};
  }
  ceres::Problem problem;
  for (const PoseGraphEdge& edge : edges) {
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseResidual, 4, 4, 4>(
        new RelativePoseResidual(edge.T_from_to, edge.sigma_p, edge.sigma_yaw));
    problem.AddResidualBlock(cost, nullptr, x[edge.from].data(), x[edge.to].data());
  }
  PoseGraphResult result;
  if (!edges.empty()) {
    // The fixed node fixes the gauge; if no edge touches it, it is simply left out.
    if (problem.HasParameterBlock(x[fixed].data())) problem.SetParameterBlockConstant(x[fixed].data());
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    // Eigen's simplicial Cholesky is single-threaded and independent of which BLAS the system
    // links into SuiteSparse (a threaded BLAS would change summation order between runs).
    if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
      solver.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    }
    solver.max_num_iterations = options.max_iterations;
    solver.function_tolerance = options.function_tolerance;
    solver.num_threads = 1;  // bit-reproducible
    solver.logging_type = ceres::SILENT;
    solver.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    result.initial_cost = summary.initial_cost;
    result.final_cost = summary.final_cost;
    result.iterations = static_cast<int>(summary.iterations.size());
    result.status = summary.termination_type == ceres::CONVERGENCE ? PoseGraphStatus::Converged
                                                                   : PoseGraphStatus::NoConvergence;
  }
  result.poses.resize(initial.size());
  for (std::size_t i = 0; i < initial.size(); ++i) {
    result.poses[i] = Pose4{Vec3(x[i][0], x[i][1], x[i][2]), wrapAngle(x[i][3])};
  }
  return result;
}

}  // namespace real::sim
