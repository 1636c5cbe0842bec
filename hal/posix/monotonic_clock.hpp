// SPDX-License-Identifier: MIT
// The wall clock of the real-time loop: CLOCK_MONOTONIC with absolute-deadline sleeps (the hal::Clock backend of
// strider-fw, strider-jitter and strider-sim --realtime).
#pragma once

#include <cstdint>

#include "hal/joint_bus.hpp"

namespace strider::hal {

/// CLOCK_MONOTONIC with absolute-deadline sleeps (clock_nanosleep TIMER_ABSTIME, EINTR-safe). @rt safe
class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() const noexcept override;
  void SleepUntil(std::int64_t t_ns) noexcept override;
};

}  // namespace strider::hal
