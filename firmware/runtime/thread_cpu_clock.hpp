// SPDX-License-Identifier: MIT
// CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID): what the thread computed, without the time it was
// preempted or asleep. One system call (no vDSO for this clock), ~0.3 us.
#pragma once

#include <ctime>

namespace strider::firmware {

/// CPU time of the calling thread [us]. @rt safe
inline double ThreadCpuUs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace strider::firmware
