#pragma once
// The distinct end voxels of one frame (InsertionMode::Downsampled): an open-addressing hash
// table keyed by the packed voxel key, accumulating the sum and count of the points that end
// in each voxel, iterated in first-seen order and cleared in O(entries).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace real::detail {

class EndVoxelTable {
 public:
  /// Bit 63 of a key separates truncated (free-only) ray ends from returns in the same voxel.
  static constexpr std::uint64_t kTruncatedBit = std::uint64_t(1) << 63;

  /// Packs a voxel key (each axis within +-2^20) into 63 bits, 21 per axis.
  static std::uint64_t pack(int x, int y, int z) {
    return std::uint64_t(x + (1 << 20)) | (std::uint64_t(y + (1 << 20)) << 21) |
           (std::uint64_t(z + (1 << 20)) << 42);
  }
  static void unpack(std::uint64_t packed, int* key) {
    for (int a = 0; a < 3; ++a) key[a] = int((packed >> (21 * a)) & ((1u << 21) - 1)) - (1 << 20);
  }

  struct Entry {
    std::uint64_t key = kEmpty;
    double sum[3] = {0.0, 0.0, 0.0};  ///< [m] sum of the points ending in the voxel
    std::uint32_t count = 0;
  };

  EndVoxelTable() { slots_.resize(kInitialCapacity); }

  void clear() {
    for (const std::uint32_t s : used_) slots_[s] = Entry{};
    used_.clear();
    last_key_ = kEmpty;
  }
  /// Adds point p to the entry of `key`. Consecutive points of an image mostly share a voxel,
  /// so the previous entry is checked before hashing.
  void add(std::uint64_t key, double px, double py, double pz) {
    const double p[3] = {px, py, pz};
    add(key, p, 1);
  }
  /// Adds `count` points whose coordinates sum to `sum`.
  void add(std::uint64_t key, const double* sum, std::uint32_t count) {
    if (key != last_key_) {
      last_slot_ = find(key);
      last_key_ = key;
    }
    Entry& e = slots_[last_slot_];
    for (int a = 0; a < 3; ++a) e.sum[a] += sum[a];
    e.count += count;
  }
  std::size_t size() const { return used_.size(); }
  /// The i-th distinct key added (first-seen order).
  const Entry& entry(std::size_t i) const { return slots_[used_[i]]; }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  static constexpr std::size_t kInitialCapacity = std::size_t(1) << 14;

  std::uint32_t find(std::uint64_t key) {
    if (2 * (used_.size() + 1) > slots_.size()) grow();
    const std::size_t mask = slots_.size() - 1;
    std::size_t s = hash(key) & mask;
    while (slots_[s].key != key) {
      if (slots_[s].key == kEmpty) {
        slots_[s].key = key;
        used_.push_back(std::uint32_t(s));
        break;
      }
      s = (s + 1) & mask;
    }
    return std::uint32_t(s);
  }
  static std::size_t hash(std::uint64_t key) {
    return std::size_t((key * 0x9E3779B97F4A7C15ull) >> 40);  // 24 bits: up to 2^24 slots
  }
  void grow() {
    std::vector<Entry> old(slots_.size() * 2);
    old.swap(slots_);
    const std::vector<std::uint32_t> order = std::move(used_);
    used_.clear();
    const std::size_t mask = slots_.size() - 1;
    for (const std::uint32_t o : order) {
      std::size_t s = hash(old[o].key) & mask;
      while (slots_[s].key != kEmpty) s = (s + 1) & mask;
      slots_[s] = old[o];
      used_.push_back(std::uint32_t(s));
    }
    last_key_ = kEmpty;
  }

  std::vector<Entry> slots_;
  std::vector<std::uint32_t> used_;  ///< occupied slots in first-seen order
  std::uint64_t last_key_ = kEmpty;
  std::uint32_t last_slot_ = 0;
};

}  // namespace real::detail
