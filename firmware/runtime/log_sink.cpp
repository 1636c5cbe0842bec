// SPDX-License-Identifier: MIT
#include "firmware/runtime/log_sink.hpp"

#include <chrono>

namespace strider::firmware {
namespace {
double WallS() {
  using namespace std::chrono;
  return static_cast<double>(duration_cast<nanoseconds>(steady_clock::now().time_since_epoch()).count()) * 1e-9;
}
}  // namespace

LogSink::LogSink() : rings_(std::make_unique<Rings>()) {}

LogSink::~LogSink() { Stop("closed (destructor)"); }

void LogSink::Open(const LogOptions& options) {
  recorder_.Open(options);
  opened_ = true;
}

std::size_t LogSink::Drain() {
  if (!opened_) return 0;
  std::size_t n = 0;
  // Events and plans first: a fault's event pins the full-rate window before the ticks after it are written.
  EventRecord e;
  while (rings_->events.Pop(&e)) recorder_.AddEvent(e);
  while (rings_->plans.Pop(&plan_scratch_)) recorder_.AddPlan(plan_scratch_);
  OperatorRecord o;
  while (rings_->ops.Pop(&o)) recorder_.AddOperator(o);
  while (rings_->ticks.Pop(&scratch_)) {
    recorder_.AddTick(scratch_);
    ++n;
  }
  written_ += n;
  recorder_.mutable_counters().ring_drops = drops();
  recorder_.Poll(WallS());
  return n;
}

void LogSink::StartWorker(int period_ms) {
  run_.store(true);
  worker_ = std::thread([this, period_ms] {
    while (run_.load(std::memory_order_acquire)) {
      Drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
    }
    Drain();
  });
}

void LogSink::Stop(const std::string& end_text) {
  if (worker_.joinable()) {
    run_.store(false, std::memory_order_release);
    worker_.join();
  }
  if (!opened_) return;
  Drain();
  recorder_.Close(end_text);
  opened_ = false;
}

}  // namespace strider::firmware
