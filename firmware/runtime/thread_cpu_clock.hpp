// SPDX-License-Identifier: MIT
// CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID): what the thread computed, without the time it was
// preempted or asleep. One system call (no vDSO for this clock), ~0.3 us.
#pragma once

#include <chrono>
#include <ctime>

namespace strider::firmware {

/// CPU time of the calling thread [us]. @rt safe
inline double ThreadCpuUs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

/// Wall-clock and thread CPU time spent in inline solves since they were last taken (the lockstep stand-ins of the
/// MPC and planner threads report it so that the RT tick's figures can leave it out). @rt safe
class InlineSolveTime {
 public:
  void Start() noexcept {
    wall0_ = std::chrono::steady_clock::now();
    cpu0_ = ThreadCpuUs();
  }
  /// Ends the interval started by Start(); returns its wall time [us].
  double Stop() noexcept {
    const double wall = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - wall0_).count();
    wall_us_ += wall;
    cpu_us_ += ThreadCpuUs() - cpu0_;
    return wall;
  }
  double TakeWallUs() noexcept { return Take(&wall_us_); }
  double TakeCpuUs() noexcept { return Take(&cpu_us_); }

 private:
  static double Take(double* v) noexcept {
    const double x = *v;
    *v = 0.0;
    return x;
  }
  std::chrono::steady_clock::time_point wall0_{};
  double cpu0_ = 0.0, wall_us_ = 0.0, cpu_us_ = 0.0;
};

}  // namespace strider::firmware
