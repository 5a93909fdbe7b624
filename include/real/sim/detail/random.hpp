#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace real::sim::detail {

/// Seeded random numbers whose sequence is fixed by the C++ standard: std::mt19937_64's output
/// is specified bit for bit, while std::normal_distribution is not (libstdc++ and libc++ differ),
/// so normals come from our own Box–Muller transform of its raw output.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in (0, 1): 53 random bits, never 0 (log-safe) and never 1.
  double uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53; }

  /// Standard normal (Box–Muller; the second value of each pair is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    constexpr double kTwoPi = 6.283185307179586476925;
    const double radius = std::sqrt(-2.0 * std::log(uniform()));
    const double angle = kTwoPi * uniform();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace real::sim::detail
