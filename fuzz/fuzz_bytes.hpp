#pragma once
// The byte formats of the binary fuzz targets (fuzz_integrate, fuzz_explorer), read by the
// targets and written by make_seeds, so that the seeds mean what the targets read. Reading
// past the end gives zeros: every input is a valid program, the mutator only changes which.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace real::fuzz {

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  /// A float as stored: any bit pattern (NaN, inf, denormals, 1e38) reaches the code.
  float f32() {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits |= static_cast<std::uint32_t>(u8()) << (8 * i);
    float v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  /// lo + (hi - lo) * byte / 255: a value inside a range the target chooses.
  double range(double lo, double hi) { return lo + (hi - lo) * u8() / 255.0; }
  /// An index in [0, n) (n >= 1).
  int pick(int n) { return u8() % n; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

class ByteWriter {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v & 0xff));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void f32(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof v);
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(bits >> (8 * i)));
  }
  /// The byte ByteReader::range(lo, hi) reads back as the value nearest `v`.
  void range(double v, double lo, double hi) {
    const double t = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
    u8(static_cast<std::uint8_t>(std::lround(255.0 * t)));
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

}  // namespace real::fuzz
