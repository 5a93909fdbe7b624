#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace real {

/// The one exception type of the library. It is thrown for misuse only (invalid options,
/// non-finite input, a file that cannot be read); expected outcomes such as "no frontier" or
/// "goal unreachable" are reported through each module's `Status` instead.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

/// Throws real::Error with `message` when `condition` is false.
inline void require(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

/// Formats a value for an error message ("1.5", "nan", "(1, 2, nan)").
template <typename T>
std::string toString(const T& value) {
  std::ostringstream os;
  if constexpr (std::is_base_of_v<Eigen::DenseBase<T>, T>) {
    os << '(';
    for (Eigen::Index i = 0; i < value.size(); ++i) os << (i ? ", " : "") << value(i);
    os << ')';
  } else {
    os << value;
  }
  return os.str();
}

/// Requires `value` to be finite; the message names `what` and the bad value. `what` is a
/// string_view so that a literal costs no allocation unless the check fails (these checks sit
/// in every polynomial solve).
template <typename T>
void requireFinite(const T& value, std::string_view what) {
  bool finite = true;
  if constexpr (std::is_base_of_v<Eigen::DenseBase<T>, T>) {
    finite = value.allFinite();
  } else {
    finite = std::isfinite(value);
  }
  if (!finite) throw Error(std::string(what) + " must be finite, got " + toString(value));
}

/// Requires `value > 0` (and finite); the message names `what` and the bad value.
inline void requirePositive(double value, std::string_view what) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw Error(std::string(what) + " must be > 0, got " + toString(value));
  }
}

/// Requires `value >= 0` (and finite); the message names `what` and the bad value.
inline void requireNonNegative(double value, std::string_view what) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw Error(std::string(what) + " must be >= 0, got " + toString(value));
  }
}

/// Requires lo < value <= hi (lo <= value <= hi with `closed_below`), finite; the message names
/// `what`, the accepted range with its `unit` and the bad value:
/// "ExplorerOptions.yaw_rate_max must be in (0, 10] rad/s, got 1e+300".
inline void requireInRange(double value, double lo, double hi, std::string_view what, std::string_view unit,
                           bool closed_below = false) {
  const bool above = closed_below ? value >= lo : value > lo;
  if (!(above && value <= hi)) {
    throw Error(std::string(what) + " must be in " + (closed_below ? "[" : "(") + toString(lo) + ", " + toString(hi) +
                "]" + (unit.empty() ? "" : " ") + std::string(unit) + ", got " + toString(value));
  }
}

}  // namespace detail
}  // namespace real
