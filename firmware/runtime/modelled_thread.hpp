// SPDX-License-Identifier: MIT
// Lockstep's model of one solver thread, shared by the MPC and planner stand-ins (mpc_runtime.hpp,
// planner_runtime.hpp): one job at a time; a job submitted while the modelled thread is busy waits and a newer one
// replaces it (the real workers take the newest); a result becomes visible a modelled latency after its job started.
// Deterministic: time is the loop's, passed in.
#pragma once

#include <cstdint>

namespace strider::firmware {

/// @rt safe (no allocation; Job and Result are copied)
template <typename Job, typename Result>
class ModelledSolverThread {
 public:
  /// Queues `job` at loop time t (replacing a waiting one, counted). Returns false when the thread is busy at t.
  bool Submit(const Job& job, double t) noexcept {
    if (has_waiting_) ++superseded_;
    waiting_ = job;
    has_waiting_ = true;
    return !(t + kEps < busy_until_);
  }
  /// The job to run at t when the thread is free and one waits (solve it into pending(), then Started()); else
  /// nullptr.
  const Job* Take(double t) noexcept {
    if (!has_waiting_ || t + kEps < busy_until_) return nullptr;
    Reveal(t);  // the job before has ended: its result is out before pending() is reused for this one
    has_waiting_ = false;
    return &waiting_;
  }
  Result& pending() noexcept { return pending_; }
  /// The job taken at t keeps the thread busy for `latency_s`; with `publish` its result becomes visible then.
  void Started(double t, double latency_s, bool publish) noexcept {
    busy_until_ = t + latency_s;
    if (publish) has_pending_ = true;
  }
  /// The newest result visible at t (the default-constructed Result before the first).
  const Result& Latest(double t) noexcept {
    Reveal(t);
    return current_;
  }
  std::uint64_t superseded() const noexcept { return superseded_; }

 private:
  void Reveal(double t) noexcept {
    if (has_pending_ && t + kEps >= busy_until_) {
      current_ = pending_;
      has_pending_ = false;
    }
  }

  static constexpr double kEps = 1e-9;
  Job waiting_{};
  bool has_waiting_ = false;
  Result pending_{}, current_{};
  bool has_pending_ = false;
  double busy_until_ = -1e300;  ///< modelled end of the job in flight [s]
  std::uint64_t superseded_ = 0;
};

}  // namespace strider::firmware
