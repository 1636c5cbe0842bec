// SPDX-License-Identifier: MIT
#include "firmware/runtime/log_sink.hpp"

#include <chrono>

#include "control/core/status.hpp"

namespace strider::firmware {
namespace {
constexpr const char* kLogHeader =
    "t,cycle,mode,faults,est_x,est_y,est_z,roll,pitch,yaw,com_x,com_y,com_z,com_ref_x,com_ref_y,com_ref_z,"
    "lfoot_x,lfoot_y,lfoot_z,rfoot_x,rfoot_y,rfoot_z,stance_l,stance_r,lfoot_ref_x,lfoot_ref_y,lfoot_ref_z,"
    "rfoot_ref_x,rfoot_ref_y,rfoot_ref_z,fz_l,fz_r,mpc_seq,mpc_age,plan_seq,mpc_solved,mpc_iterations,"
    "planner_ran,planner_iterations,planner_clearance,planner_safe,wbc_iterations,wbc_status,"
    "true_x,true_y,true_z,true_com_x,true_com_y,true_com_z,true_lfoot_x,true_lfoot_y,true_lfoot_z,"
    "true_rfoot_x,true_rfoot_y,true_rfoot_z,clearance,obstacles,o0_x,o0_y,o0_z,o1_x,o1_y,o1_z\n";
constexpr const char* kTimingHeader = "t,cycle,tick_us,wbc_us,planner_us,mpc_solve_ms\n";

void V3(std::FILE* f, const core::Vec3& v) { std::fprintf(f, ",%.9g,%.9g,%.9g", v.x(), v.y(), v.z()); }
}  // namespace

LogSink::~LogSink() { Stop(); }

void LogSink::Open(const std::string& dir) {
  log_ = std::fopen((dir + "/log.csv").c_str(), "w");
  timing_ = std::fopen((dir + "/timing.csv").c_str(), "w");
  if (log_ == nullptr || timing_ == nullptr)
    throw core::ConfigError("--out: cannot create log files in '" + dir + "'");
  std::fputs(kLogHeader, log_);
  std::fputs(kTimingHeader, timing_);
}

void LogSink::Write(const LogRecord& r) {
  std::FILE* f = log_;
  std::fprintf(f, "%.6f,%llu,%u,%llu", r.t, static_cast<unsigned long long>(r.cycle), unsigned{r.mode},
               static_cast<unsigned long long>(r.faults));
  V3(f, r.est_base);
  V3(f, r.rpy);
  V3(f, r.com);
  V3(f, r.com_ref);
  V3(f, r.foot[0]);
  V3(f, r.foot[1]);
  std::fprintf(f, ",%u,%u", unsigned{r.stance[0]}, unsigned{r.stance[1]});
  V3(f, r.foot_ref[0]);
  V3(f, r.foot_ref[1]);
  std::fprintf(f, ",%.9g,%.9g,%llu,%.9g,%u,%u,%d,%u,%d,%.9g,%u,%d,%d", r.fz[0], r.fz[1],
               static_cast<unsigned long long>(r.mpc_seq), r.mpc_age, r.plan_seq, unsigned{r.mpc_solved},
               r.mpc_iterations, unsigned{r.planner_ran}, r.planner_iterations, r.planner_clearance,
               unsigned{r.planner_safe}, r.wbc_iterations, r.wbc_status);
  V3(f, r.true_base);
  V3(f, r.true_com);
  V3(f, r.true_foot[0]);
  V3(f, r.true_foot[1]);
  std::fprintf(f, ",%.9g,%d", r.clearance, r.obstacles);
  V3(f, r.obstacle[0]);
  V3(f, r.obstacle[1]);
  std::fputc('\n', f);
  std::fprintf(timing_, "%.6f,%llu,%.3f,%.3f,%.3f,%.3f\n", r.t, static_cast<unsigned long long>(r.cycle), r.tick_us,
               r.wbc_us, r.planner_us, r.mpc_solve_ms);
  ++written_;
}

std::size_t LogSink::Drain() {
  if (log_ == nullptr) return 0;
  std::size_t n = 0;
  LogRecord r;
  while (ring_.Pop(&r)) {
    Write(r);
    ++n;
  }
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

void LogSink::Stop() {
  if (worker_.joinable()) {
    run_.store(false, std::memory_order_release);
    worker_.join();
  }
  Drain();
  if (log_ != nullptr) std::fclose(log_);
  if (timing_ != nullptr) std::fclose(timing_);
  log_ = timing_ = nullptr;
}

}  // namespace strider::firmware
