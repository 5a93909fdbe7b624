#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "real/core/error.hpp"

namespace real {

/// The shortest open path from a start through every one of n sites (each visited once, no
/// return): the order in which the global planner's tour visits the frontier clusters nearest to
/// the vehicle (docs/architecture.md, "Global target: a tour"). Not in the paper, whose eq. 6
/// picks one cluster greedily; FUEL and TARE plan such a tour over their viewpoints.
struct OpenTour {
  std::vector<std::size_t> order;                        ///< site indices in visiting order
  double length = std::numeric_limits<double>::infinity();  ///< [m] cost of the whole path
};

/// The most sites shortestOpenTour solves exactly (its table holds 2^n * n costs: 64 kB at 12).
inline constexpr std::size_t kMaxTourSites = 12;

/// Exact shortest open tour (Held-Karp dynamic programming over subsets, O(2^n n^2)).
/// `from_start[i]` is the cost from the start to site i; `between[i][j]` the cost from site i to
/// site j (need not be symmetric; the diagonal is not read). Infinite costs mark legs that do not
/// exist. With `first`, the tour must visit that site first (the cost of keeping a committed
/// target, compared with the unconstrained tour). Ties go to the tour found first in subset order,
/// so the result is deterministic. An empty input gives an empty tour of length 0; a tour with no
/// finite path has length +inf and an empty order.
/// Throws real::Error for more than kMaxTourSites sites, a cost matrix of the wrong shape, a
/// negative or NaN cost, or `first` out of range.
inline OpenTour shortestOpenTour(const std::vector<double>& from_start,
                                 const std::vector<std::vector<double>>& between,
                                 std::optional<std::size_t> first = std::nullopt) {
  const std::size_t n = from_start.size();
  detail::require(n <= kMaxTourSites, "shortestOpenTour: at most " + std::to_string(kMaxTourSites) +
                                          " sites, got " + std::to_string(n));
  detail::require(between.size() == n, "shortestOpenTour: between must have " + std::to_string(n) +
                                           " rows, got " + std::to_string(between.size()));
  const auto requireCost = [](double c, const std::string& what) {
    detail::require(!std::isnan(c) && c >= 0.0, "shortestOpenTour: " + what + " must be >= 0 (or +inf), got " +
                                                     std::to_string(c));
  };
  for (std::size_t i = 0; i < n; ++i) {
    requireCost(from_start[i], "from_start[" + std::to_string(i) + "]");
    detail::require(between[i].size() == n, "shortestOpenTour: between[" + std::to_string(i) + "] must have " +
                                                std::to_string(n) + " entries, got " +
                                                std::to_string(between[i].size()));
    for (std::size_t j = 0; j < n; ++j) {
      if (i != j) requireCost(between[i][j], "between[" + std::to_string(i) + "][" + std::to_string(j) + "]");
    }
  }
  detail::require(!first || *first < n, "shortestOpenTour: first must be < " + std::to_string(n) + ", got " +
                                            std::to_string(first.value_or(0)));
  OpenTour tour;
  if (n == 0) {
    tour.length = 0.0;
    return tour;
  }
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t subsets = std::size_t{1} << n;
  // cost[S * n + j]: the cheapest path from the start through exactly the sites in S, ending at j.
  std::vector<double> cost(subsets * n, inf);
  std::vector<unsigned char> previous(subsets * n, 0);
  for (std::size_t j = 0; j < n; ++j) {
    if (!first || *first == j) cost[(std::size_t{1} << j) * n + j] = from_start[j];
  }
  for (std::size_t S = 1; S < subsets; ++S) {
    for (std::size_t j = 0; j < n; ++j) {
      const double c = cost[S * n + j];
      if (!(S >> j & 1) || !std::isfinite(c)) continue;
      for (std::size_t k = 0; k < n; ++k) {
        if (S >> k & 1) continue;
        const std::size_t T = S | (std::size_t{1} << k);
        const double via = c + between[j][k];
        if (via < cost[T * n + k]) {
          cost[T * n + k] = via;
          previous[T * n + k] = static_cast<unsigned char>(j);
        }
      }
    }
  }
  const std::size_t all = subsets - 1;
  std::size_t last = n;
  for (std::size_t j = 0; j < n; ++j) {
    if (cost[all * n + j] < tour.length) {
      tour.length = cost[all * n + j];
      last = j;
    }
  }
  if (last == n) return tour;
  for (std::size_t S = all, j = last;;) {
    tour.order.push_back(j);
    const std::size_t T = S & ~(std::size_t{1} << j);
    if (T == 0) break;
    j = previous[S * n + j];
    S = T;
  }
  std::reverse(tour.order.begin(), tour.order.end());
  return tour;
}

}  // namespace real
