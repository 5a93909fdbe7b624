#pragma once
// Test helper: the bit pattern of a double, for "bit-identical" determinism checks.

#include <cstdint>
#include <cstring>

namespace real::test {

inline std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

}  // namespace real::test
