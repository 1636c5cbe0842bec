// SPDX-License-Identifier: MIT
// Wait-free single-producer / single-consumer triple buffer: the writer never blocks, the reader always gets the
// newest complete value. Used for the MPC -> RT plan hand-off.
#pragma once

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace strider::core {

/// Three slots: one owned by the writer, one by the reader, one "middle" slot exchanged atomically. The middle
/// index carries a "fresh" bit set by the writer and cleared by the reader.
template <typename T>
class TripleBuffer {
  // T must copy without allocating or throwing (fixed-size POD-like types; Eigen fixed-size members are fine even
  // though their assignment is not declared noexcept).
  static_assert(std::is_copy_assignable_v<T>, "T must be copy-assignable");

 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) {
    for (auto& s : slots_) s = initial;
  }

  /// Writer: the slot to fill. @rt safe
  T& write_slot() noexcept { return slots_[write_]; }
  /// Writer: publishes the filled slot (the previous unread value, if any, is dropped). @rt safe
  void Publish() noexcept {
    const std::uint8_t prev = middle_.exchange(static_cast<std::uint8_t>(write_ | kFresh), std::memory_order_acq_rel);
    write_ = static_cast<std::uint8_t>(prev & kIndexMask);
  }
  /// Writer convenience: copies `value` in and publishes. @rt safe
  void Write(const T& value) noexcept {
    write_slot() = value;
    Publish();
  }

  /// Reader: takes the newest published value if there is one. Returns true when it is new. @rt safe
  bool Update() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t prev = middle_.exchange(read_, std::memory_order_acq_rel);
    read_ = static_cast<std::uint8_t>(prev & kIndexMask);
    return true;
  }
  /// Reader: the current value (valid until the next Update()). @rt safe
  const T& read() const noexcept { return slots_[read_]; }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;
  T slots_[3]{};
  std::uint8_t write_ = 0;                  // writer-owned
  std::uint8_t read_ = 1;                   // reader-owned
  std::atomic<std::uint8_t> middle_{2};     // shared
};

}  // namespace strider::core
