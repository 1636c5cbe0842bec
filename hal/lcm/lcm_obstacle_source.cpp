// SPDX-License-Identifier: MIT
// The RT side of the LCM obstacle path: stamp conversion into loop time and the staleness rule.
#include "hal/lcm/lcm_obstacle_source.hpp"

namespace strider::hal::lcm {

core::Status LcmObstacleSource::Read(core::ObstacleSet* out) noexcept {
  const double t_loop = static_cast<double>(loop_clock_.now_ns() - epoch_ns_) * 1e-9;
  bool fresh = false;
  if (buffer_.Update()) {
    const ObstacleArrival& a = buffer_.read();
    const double age = a.age_at_arrival_s + static_cast<double>(mono_now_ns_() - a.arrival_mono_ns) * 1e-9;
    held_ = a.set;
    measured_t_ = t_loop - age;
    held_.t = measured_t_;
    freshness_ = core::ObstacleFreshness::kFresh;
    fresh = true;
  }
  if (freshness_ == core::ObstacleFreshness::kNever) return core::Status::kWouldBlock;
  age_s_ = t_loop - measured_t_;
  if (age_s_ > stale_s_) {
    if (freshness_ == core::ObstacleFreshness::kStale) return core::Status::kWouldBlock;
    // Frozen: where they were last seen, not moving (see the class comment).
    freshness_ = core::ObstacleFreshness::kStale;
    for (int i = 0; i < held_.count; ++i) held_.obstacle[static_cast<std::size_t>(i)].v_WO.setZero();
    held_.t = t_loop;
    *out = held_;
    return core::Status::kOk;
  }
  if (!fresh) return core::Status::kWouldBlock;
  ++delivered_;
  *out = held_;
  return core::Status::kOk;
}

}  // namespace strider::hal::lcm
