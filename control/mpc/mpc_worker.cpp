// SPDX-License-Identifier: MIT
// MpcWorker: the MPC thread and its wait-free hand-offs.
#include "control/mpc/mpc_worker.hpp"

#include <chrono>

namespace strider::mpc {

using core::Status;

MpcWorker::~MpcWorker() { Stop(); }

Status MpcWorker::Init(const MpcConfig& config, const MpcWorkerOptions& options) {
  Stop();
  options_ = options;
  const Status st = solver_.Init(config);
  initialised_ = st == Status::kOk;
  return st;
}

Status MpcWorker::Start() {
  if (!initialised_) return Status::kNotInitialised;
  if (options_.mode != MpcWorkerOptions::Mode::kThreaded) return Status::kInvalidInput;
  if (running_.exchange(true)) return Status::kOk;
  thread_ = std::thread([this] { Run(); });
  return Status::kOk;
}

void MpcWorker::Stop() {
  running_.store(false, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

Status MpcWorker::SolveAndPublish(const MpcInput& input, core::MpcPlan* copy) {
  core::MpcPlan& slot = plans_.write_slot();
  const std::uint64_t before = slot.seq;
  const std::uint64_t cold_before = solver_.stats().cold_starts;
  const Status st = solver_.Solve(input, &slot);
  ++solves_;
  if (solver_.stats().cold_starts != cold_before) ++cold_;
  if (slot.seq != before && slot.seq != 0) {  // a fresh or a fallback plan
    if (copy != nullptr) *copy = slot;
    plans_.Publish();
    ++published_;
    if (st != Status::kOk && st != Status::kIterationLimit) ++failures_;
    if (slot.outcome == core::MpcOutcome::kOptimal) ++optimal_;
    if (slot.outcome == core::MpcOutcome::kAcceptable) ++acceptable_;
    if (slot.outcome == core::MpcOutcome::kCapped) ++capped_;
  } else if (st != Status::kOk) {
    ++invalid_;
  }
  return st;
}

Status MpcWorker::SolveSync(const MpcInput& input, core::MpcPlan* out) {
  if (!initialised_) return Status::kNotInitialised;
  return SolveAndPublish(input, out);
}

void MpcWorker::Run() {
  using Clock = std::chrono::steady_clock;
  const auto idle = std::chrono::duration<double>(options_.idle_poll_s);
  const auto period = std::chrono::duration<double>(options_.min_period_s);
  Clock::time_point last_start{};
  while (running_.load(std::memory_order_acquire)) {
    if (options_.min_period_s > 0.0 && Clock::now() - last_start < period) {
      std::this_thread::sleep_for(idle);
      continue;
    }
    if (!input_.Update()) {
      std::this_thread::sleep_for(idle);
      continue;
    }
    last_start = Clock::now();
    try {
      SolveAndPublish(input_.read(), nullptr);
    } catch (...) {  // the library boundary: nothing escapes the worker thread
      ++exceptions_;
    }
  }
}

MpcWorkerStats MpcWorker::stats() const noexcept {
  MpcWorkerStats s;
  s.solves = solves_.load();
  s.published = published_.load();
  s.failures = failures_.load();
  s.invalid_inputs = invalid_.load();
  s.cold_starts = cold_.load();
  s.exceptions = exceptions_.load();
  s.optimal = optimal_.load();
  s.acceptable = acceptable_.load();
  s.capped = capped_.load();
  return s;
}

}  // namespace strider::mpc
