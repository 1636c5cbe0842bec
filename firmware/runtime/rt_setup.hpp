// SPDX-License-Identifier: MIT
// Real-time set-up of the calling thread and the wall clock of the real-time loop: mlockall, stack prefault,
// SCHED_FIFO priority, CPU affinity, and whether each privilege was actually granted.
#pragma once

#include <cstdint>
#include <string>


namespace strider::firmware {

struct RtRequest {
  int priority = 0;          ///< SCHED_FIFO priority 1..99; 0 = leave SCHED_OTHER
  int cpu = -1;              ///< pin to this CPU; -1 = no affinity
  bool lock_memory = true;   ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes = 512 * 1024;
};

/// What the kernel granted (checked, not assumed).
struct RtGrant {
  bool memory_locked = false;
  bool fifo = false;
  int priority = 0;
  bool affinity = false;
  int cpu = -1;
  bool stack_prefaulted = false;
  std::string errors;  ///< one line per refused privilege, with errno text
  bool all_granted(const RtRequest& r) const {
    return (!r.lock_memory || memory_locked) && (r.priority == 0 || fifo) && (r.cpu < 0 || affinity);
  }
  std::string Describe() const;
};

/// Process-wide glibc malloc tuning for a long-running controller: no trimming of the heap top and no mmap for blocks
/// below 256 MB, so memory once touched (and locked) stays mapped; this also cuts the Ipopt worker's allocation cost
/// by about a third (measured on the MPC benchmark). Call once at start-up, before the threads. @rt init-only
void TuneMalloc();

/// Applies the request to the calling thread. Never throws; see RtGrant::errors. @rt init-only
RtGrant SetUpRealtimeThread(const RtRequest& request);

/// Lower-priority worker threads (MPC, log): SCHED_FIFO at `priority` (0 = SCHED_OTHER) and optional CPU.
RtGrant SetUpWorkerThread(int priority, int cpu);
/// Same, for another thread (e.g. a std::thread started by a library) given its native handle.
RtGrant SetUpThread(std::uint64_t native_handle, int priority, int cpu);

}  // namespace strider::firmware
