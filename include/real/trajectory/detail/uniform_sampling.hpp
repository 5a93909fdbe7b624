#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "real/trajectory/polynomial.hpp"

namespace real::detail {

/// Powers [t_m^k] (row k, column m) of the n + 1 uniform instants t_m = m T / n.
using SampleBasis = Eigen::Matrix<double, 8, Eigen::Dynamic>;

inline SampleBasis sampleBasis(double T, int n) {
  SampleBasis basis(8, n + 1);
  for (int m = 0; m <= n; ++m) {
    const double t = T * m / n;
    double power = 1.0;
    for (int k = 0; k < 8; ++k, power *= t) basis(k, m) = power;
  }
  return basis;
}

/// The points of one segment at the instants of `basis` (one small product).
inline Eigen::Matrix3Xd samplesAt(const PolynomialSegment<3>& segment, const SampleBasis& basis) {
  return segment.coefficients().transpose().lazyProduct(basis);
}

/// Chooses a common number n of uniform time intervals for segments that share one duration
/// so that every chord between consecutive points (n + 1 per segment, both ends included) is
/// <= `spacing`; returns the largest chord. A coarse pass at 16 intervals predicts n from its
/// largest chord (chords shrink like 1/n); n then grows until the bound holds. When `out` is
/// given, the points go there in consecutive column blocks, one per segment.
inline double sampleUniform(const std::vector<PolynomialSegment<3>>& segments, double spacing,
                            Eigen::Matrix3Xd* out, int& n, SampleBasis* basis_out = nullptr) {
  n = 16;
  bool coarse = true;
  const double T = segments.empty() ? 1.0 : segments.front().duration();
  Eigen::Matrix3Xd scratch;
  for (int attempt = 0;; ++attempt) {
    const SampleBasis basis = sampleBasis(T, n);
    const Eigen::Index cols = n + 1;
    const bool store = out != nullptr && !coarse;
    if (store) out->resize(3, static_cast<Eigen::Index>(segments.size()) * cols);
    scratch.resize(3, cols);
    double gap = 0.0;
    for (std::size_t s = 0; s < segments.size(); ++s) {
      auto block = store ? out->middleCols(static_cast<Eigen::Index>(s) * cols, cols)
                         : scratch.middleCols(0, cols);
      block.noalias() = segments[s].coefficients().transpose().lazyProduct(basis);
      gap = std::max(gap, (block.rightCols(n) - block.leftCols(n)).colwise().norm().maxCoeff());
    }
    if (!coarse && (gap <= spacing || attempt == 8)) {
      if (basis_out) *basis_out = basis;
      return gap;
    }
    n = std::max(1, static_cast<int>(std::ceil(n * 1.02 * gap / spacing)) + (coarse ? 0 : 1));
    coarse = false;
  }
}

}  // namespace real::detail
