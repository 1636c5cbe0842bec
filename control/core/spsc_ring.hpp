// SPDX-License-Identifier: MIT
// Fixed-capacity lock-free single-producer / single-consumer ring with a drop counter: the producer never waits.
// Used for the RT -> log path.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace strider::core {

template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two");
  // T must copy without allocating or throwing (fixed-size POD-like types; Eigen fixed-size members are fine even
  // though their assignment is not declared noexcept).
  static_assert(std::is_copy_assignable_v<T>, "T must be copy-assignable");

 public:
  /// Producer: copies `item` in; when full, drops it and counts the drop. Returns false on drop. @rt safe
  bool Push(const T& item) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= Capacity) {
      drops_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (Capacity - 1)] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Consumer: pops the oldest item into `out`. Returns false when empty.
  bool Pop(T* out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t head = head_.load(std::memory_order_acquire);
    if (tail == head) return false;
    *out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  std::uint64_t drops() const noexcept { return drops_.load(std::memory_order_relaxed); }
  static constexpr std::size_t capacity() { return Capacity; }

 private:
  std::array<T, Capacity> slots_{};
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  alignas(64) std::atomic<std::uint64_t> drops_{0};
};

}  // namespace strider::core
