#pragma once
/// \file flat_key_map.h  A hash map from 64-bit keys (voxel and octree keys) to small values in one
/// array: open addressing with linear probing, at most half full. std::unordered_map allocates a
/// node per entry; on the 1e5 points of a 3D frame that allocation and the pointer chase were a
/// tenth of a map run.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace landscape {

namespace detail {
/// A key's first slot in a table of `mask + 1` slots (Fibonacci hashing).
inline std::size_t flatHome(std::uint64_t key, std::size_t mask) {
  return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask;
}
/// Slots for `n` keys at most half full: a power of two, at least 16.
inline std::size_t flatCapacity(std::size_t n) {
  std::size_t capacity = 16;
  while (capacity < 2 * n) capacity *= 2;
  return capacity;
}
}  // namespace detail

template <typename Value>
class FlatKeyMap {
 public:
  /// The one key the map cannot hold (voxelKey and packed octree keys never reach it).
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  explicit FlatKeyMap(std::size_t expected = 0) { reserve(expected); }

  /// The value of `key`, set to `value` when the key is new; second: whether it was new.
  /// The pointer holds until the next insertion.
  std::pair<Value*, bool> tryEmplace(std::uint64_t key, const Value& value) {
    if (2 * (size_ + 1) > slots_.size()) reserve(2 * (size_ + 1));
    Slot& s = slots_[probe(key)];
    if (s.key == key) return {&s.value, false};
    s = {key, value};
    ++size_;
    return {&s.value, true};
  }
  /// The value of `key`, or null.
  const Value* find(std::uint64_t key) const {
    if (slots_.empty()) return nullptr;
    const Slot& s = slots_[probe(key)];
    return s.key == key ? &s.value : nullptr;
  }
  /// Room for `n` keys without growing.
  void reserve(std::size_t n) {
    const std::size_t capacity = detail::flatCapacity(n);
    if (capacity <= slots_.size()) return;
    std::vector<Slot> old(capacity);
    old.swap(slots_);
    for (const Slot& s : old)
      if (s.key != kEmpty) slots_[probe(s.key)] = s;
  }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Empties the map, keeping its memory.
  void clear() {
    for (Slot& s : slots_) s.key = kEmpty;
    size_ = 0;
  }

 private:
  struct Slot {
    std::uint64_t key = kEmpty;
    Value value{};
  };
  /// The slot holding `key`, or the empty one where it would go.
  std::size_t probe(std::uint64_t key) const {
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = detail::flatHome(key, mask);
    while (slots_[i].key != key && slots_[i].key != kEmpty) i = (i + 1) & mask;
    return i;
  }
  std::vector<Slot> slots_;
  std::size_t size_ = 0;
};

/// \brief A set of 64-bit keys: FlatKeyMap's table with the keys alone (8 bytes a slot).
class FlatKeySet {
 public:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  explicit FlatKeySet(std::size_t expected = 0) { reserve(expected); }
  /// Adds `key`; returns whether it was new.
  bool insert(std::uint64_t key) {
    if (2 * (size_ + 1) > slots_.size()) reserve(2 * (size_ + 1));
    std::uint64_t& s = slots_[probe(key)];
    if (s == key) return false;
    s = key;
    ++size_;
    return true;
  }
  bool contains(std::uint64_t key) const { return !slots_.empty() && slots_[probe(key)] == key; }
  void reserve(std::size_t n) {
    const std::size_t capacity = detail::flatCapacity(n);
    if (capacity <= slots_.size()) return;
    std::vector<std::uint64_t> old(capacity, kEmpty);
    old.swap(slots_);
    for (std::uint64_t k : old)
      if (k != kEmpty) slots_[probe(k)] = k;
  }
  std::size_t size() const { return size_; }
  void clear() {
    std::fill(slots_.begin(), slots_.end(), kEmpty);
    size_ = 0;
  }

 private:
  std::size_t probe(std::uint64_t key) const {
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = detail::flatHome(key, mask);
    while (slots_[i] != key && slots_[i] != kEmpty) i = (i + 1) & mask;
    return i;
  }
  std::vector<std::uint64_t> slots_;
  std::size_t size_ = 0;
};

}  // namespace landscape
