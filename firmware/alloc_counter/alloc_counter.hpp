// SPDX-License-Identifier: MIT
// Per-thread heap-allocation counter: replaces global operator new/delete and interposes malloc/calloc/realloc
// (glibc) so that every heap allocation made by the calling thread is counted while counting is enabled.
// Used by the RT loop (summary.json `rt_heap_allocations`) and by the *_no_alloc tests.
#pragma once

#include <cstdint>

namespace strider::firmware {

/// Allocation counting for the calling thread only.
class AllocCounter {
 public:
  /// Starts counting allocations of the calling thread (resets its count). @rt safe
  static void Begin() noexcept;
  /// Stops counting for the calling thread and returns the count since Begin(). @rt safe
  static std::uint64_t End() noexcept;
  /// Allocations counted so far in the calling thread (counting stays on). @rt safe
  static std::uint64_t Count() noexcept;
  /// False when built with a sanitizer, whose own allocator replaces malloc (operator new is still counted).
  static bool MallocInterposed() noexcept;
  /// Stops counting for the calling thread without resetting; returns whether it was counting. @rt safe
  static bool Suspend() noexcept;
  /// Restores the state returned by Suspend(). @rt safe
  static void Restore(bool counting) noexcept;
};

/// RAII: allocations inside this scope are not counted (work that stands in for another thread, e.g. the lockstep
/// MPC solve or the simulated physics).
class ScopedAllocPause {
 public:
  ScopedAllocPause() noexcept : was_(AllocCounter::Suspend()) {}
  ~ScopedAllocPause() { AllocCounter::Restore(was_); }
  ScopedAllocPause(const ScopedAllocPause&) = delete;
  ScopedAllocPause& operator=(const ScopedAllocPause&) = delete;

 private:
  bool was_;
};

/// RAII: counts the allocations of the current thread during its lifetime.
class ScopedAllocCount {
 public:
  ScopedAllocCount() noexcept { AllocCounter::Begin(); }
  ~ScopedAllocCount() { if (!ended_) AllocCounter::End(); }
  ScopedAllocCount(const ScopedAllocCount&) = delete;
  ScopedAllocCount& operator=(const ScopedAllocCount&) = delete;
  std::uint64_t Stop() noexcept { ended_ = true; return AllocCounter::End(); }

 private:
  bool ended_ = false;
};

}  // namespace strider::firmware
