// SPDX-License-Identifier: MIT
// hal::ObstacleSource fed by the comms thread from STRIDER_OBSTACLES (authenticated, bounded obstacles_t), with the
// measurement stamp carried into the loop's time base and a staleness bound.
#pragma once

#include <cstdint>

#include "control/core/messages/obstacle.hpp"
#include "control/core/messages/operator.hpp"
#include "control/core/triple_buffer.hpp"
#include "hal/joint_bus.hpp"

namespace strider::hal::lcm {

/// One accepted obstacle update as the comms thread hands it over.
struct ObstacleArrival {
  core::ObstacleSet set;            ///< positions, velocities, sizes (set.t unused)
  std::int64_t arrival_mono_ns = 0; ///< CLOCK_MONOTONIC when the comms thread accepted it [ns]
  double age_at_arrival_s = 0.0;    ///< robot CLOCK_REALTIME at acceptance - measurement stamp [s] (may be < 0)
  std::uint64_t seq = 0;
};

/// Time: the planner compares ObstacleSet::t with loop time, so Read() sets t = (loop now) - (age of the
/// measurement), the age being its age at arrival plus the CLOCK_MONOTONIC time since. Staleness: when the newest
/// accepted set is older than `stale_s` (no newer one arrived), Read() hands out the last set once more, frozen:
/// positions held where they were last measured, velocities zero (an old velocity extrapolated for seconds would
/// carry an obstacle anywhere, off the path included), t = now; freshness() turns kStale (the RT loop stops a walk
/// on it) until a fresh set arrives. Sets that are already stale on arrival were rejected by the verifier.
class LcmObstacleSource final : public hal::ObstacleSource {
 public:
  /// @param loop_clock the RT loop's clock (read only from Read(), on the RT thread)
  /// @param stale_s    staleness bound [s] (OperatorLimits::obstacle_max_age_s)
  /// @param mono_now_ns CLOCK_MONOTONIC reader, the clock of ObstacleArrival::arrival_mono_ns (tests pass a fake)
  /// @rt init-only
  LcmObstacleSource(const hal::Clock& loop_clock, double stale_s, std::int64_t (*mono_now_ns)() noexcept) noexcept
      : loop_clock_(loop_clock), stale_s_(stale_s), mono_now_ns_(mono_now_ns) {}
  /// The loop clock's reading at loop time 0 [ns] (RtLoop: its t0): loop time = (now_ns - epoch_ns) * 1e-9.
  /// Default 0. @rt init-only
  void SetEpoch(std::int64_t epoch_ns) noexcept { epoch_ns_ = epoch_ns; }
  /// hal::ObstacleSource: RtLoop::Run hands its t0 here. @rt init-only
  void SetLoopEpoch(std::int64_t clock_ns) noexcept override { SetEpoch(clock_ns); }

  /// Comms thread: a verified set (newer than the previous: the verifier enforces sequence order). @rt worker
  void Deliver(const ObstacleArrival& a) noexcept { buffer_.Write(a); }

  /// kOk with a newer set (or with the last one frozen, once, when it went stale); else kWouldBlock, *out
  /// untouched. @rt safe
  core::Status Read(core::ObstacleSet* out) noexcept override;
  /// @rt safe
  core::ObstacleFreshness freshness() const noexcept override { return freshness_; }
  /// Age of the newest accepted measurement at the last Read() [s], -1 before the first. @rt safe
  double age_s() const noexcept override { return age_s_; }
  /// Sets handed out fresh by Read(). @rt safe
  std::uint64_t delivered() const noexcept { return delivered_; }

 private:
  const hal::Clock& loop_clock_;
  double stale_s_;
  std::int64_t (*mono_now_ns_)() noexcept;
  std::int64_t epoch_ns_ = 0;
  core::TripleBuffer<ObstacleArrival> buffer_;
  // RT-owned.
  core::ObstacleSet held_;
  double measured_t_ = 0.0;  // loop time of the newest measurement [s]
  double age_s_ = -1.0;
  core::ObstacleFreshness freshness_ = core::ObstacleFreshness::kNever;
  std::uint64_t delivered_ = 0;
};

}  // namespace strider::hal::lcm
