// SPDX-License-Identifier: MIT
#include "firmware/runtime/planner_runtime.hpp"

#include <chrono>

#include "control/core/status.hpp"

namespace strider::firmware {
namespace {

double Solve(PlannerSolver& solver, const locomotion::PlannerRequest& rq, locomotion::PlannerReply* out) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  out->plan = rq.nominal;
  out->result = solver.Solve(rq.nominal, rq.t, rq.obstacles, &out->plan);
  out->solve_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  out->id = rq.id;
  out->walk_seq = rq.walk_seq;
  out->t = rq.t;
  return out->solve_us;
}

}  // namespace

// ---- Lockstep ----------------------------------------------------------------------------------------------------

void LockstepPlannerClient::Submit(const locomotion::PlannerRequest& request) noexcept {
  (void)thread_.Submit(request, request.t);
  StartIfFree(request.t);
}

void LockstepPlannerClient::StartIfFree(double t) noexcept {
  const locomotion::PlannerRequest* job = thread_.Take(t);
  if (job == nullptr) return;
  locomotion::PlannerReply& out = thread_.pending();
  inline_.Start();
  const double us = Solve(solver_, *job, &out);
  (void)inline_.Stop();
  ++counts_.solves;
  const double modelled_us = latency_.Us(out.result);
  if (us > modelled_us) ++counts_.latency_exceeded;
  thread_.Started(t, modelled_us * 1e-6, true);
  if (records_.size() < records_.capacity())
    records_.push_back({job->t, t, us, modelled_us, out.result.iterations, out.result.inner_iterations,
                        out.result.safe});
  // Hardest-requests capture: fill, then replace the smallest modelled latency (a copy only when it is beaten).
  int slot = num_captured_ < kCaptured ? num_captured_++ : -1;
  if (slot < 0) {
    int smallest = 0;
    for (int i = 1; i < kCaptured; ++i)
      if (captured_[static_cast<std::size_t>(i)].modelled_us < captured_[static_cast<std::size_t>(smallest)].modelled_us)
        smallest = i;
    if (modelled_us > captured_[static_cast<std::size_t>(smallest)].modelled_us) slot = smallest;
  }
  if (slot >= 0)
    captured_[static_cast<std::size_t>(slot)] = {*job, us, modelled_us, out.result.iterations,
                                                 out.result.inner_iterations, out.result.safe};
}

const locomotion::PlannerReply& LockstepPlannerClient::Latest(double t) noexcept {
  const locomotion::PlannerReply& reply = thread_.Latest(t);
  StartIfFree(t);
  return reply;
}

// ---- Threaded ----------------------------------------------------------------------------------------------------

ThreadedPlannerClient::ThreadedPlannerClient(PlannerSolver& solver) : solver_(solver) {
  thread_ = std::thread([this] { Run(); });
}

ThreadedPlannerClient::~ThreadedPlannerClient() { Stop(); }

void ThreadedPlannerClient::Stop() {
  running_.store(false, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

void ThreadedPlannerClient::Submit(const locomotion::PlannerRequest& request) noexcept {
  requests_.Write(request);
  submitted_.store(++submitted_rt_, std::memory_order_relaxed);
}

const locomotion::PlannerReply& ThreadedPlannerClient::Latest(double) noexcept {
  (void)replies_.Update();
  return replies_.read();
}

locomotion::PlannerCounts ThreadedPlannerClient::counts() const noexcept {
  locomotion::PlannerCounts c;
  c.solves = solves_.load(std::memory_order_relaxed);
  const std::uint64_t sub = submitted_.load(std::memory_order_relaxed);
  c.superseded = sub > c.solves ? sub - c.solves : 0;  // requests never solved (replaced while it was busy)
  return c;
}

void ThreadedPlannerClient::Run() {
  while (running_.load(std::memory_order_relaxed)) {
    if (!requests_.Update()) {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    (void)Solve(solver_, requests_.read(), &replies_.write_slot());
    replies_.Publish();
    solves_.fetch_add(1, std::memory_order_relaxed);
  }
}

// ---- Runtime -----------------------------------------------------------------------------------------------------

void PlannerRuntime::Init(const footstep::FootstepConfig& config, const locomotion::PlannerLatencyModel& latency,
                          bool threaded) {
  if (solver_.Init(config) != core::Status::kOk)
    throw core::ConfigError("planner: invalid footstep planner parameters");
  if (threaded)
    threaded_.emplace(solver_);
  else
    lockstep_.emplace(solver_, latency);
}

locomotion::PlannerClient& PlannerRuntime::client() noexcept {
  if (threaded_) return *threaded_;
  return *lockstep_;
}

void PlannerRuntime::Stop() {
  if (threaded_) threaded_->Stop();
}

}  // namespace strider::firmware
