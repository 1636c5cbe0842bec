// SPDX-License-Identifier: MIT
// strider-jitter: runs the RT loop (RtLoop with the standing controller) on the wall clock against a null HAL or the
// ODE world stepped inside the tick, and reports period error (wake-up minus deadline) and compute time as
// percentiles and 1 us histograms, overruns, and the real-time privileges the process actually had.
#include <pthread.h>
#include <sched.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "control/core/status.hpp"
#include "control/model/knee_coupling.hpp"
#include "control/model/robot_model.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"
#include "firmware/loaders/cli.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "control/locomotion/controller.hpp"
#include "firmware/runtime/fault_json.hpp"
#include "firmware/runtime/json_writer.hpp"
#include "firmware/runtime/linear_histogram.hpp"
#include "firmware/runtime/log_sink.hpp"
#include "control/locomotion/standing_configuration.hpp"
#include "firmware/runtime/startup.hpp"
#include "firmware/loaders/params.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "firmware/runtime/rt_setup.hpp"
#include "firmware/loaders/version.hpp"
#include "hal/null/null_hal.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "sim_hal/sim_hal.hpp"
#include "sim_hal/world/world.hpp"

namespace strider::firmware {
namespace {

// Internal range of the histograms: 100 ms of 1 us bins (percentiles exact to the microsecond up to there).
constexpr std::size_t kTrackedUs = 100000;
using Histogram = LinearHistogram<kTrackedUs>;

/// The wall clock of the loop (CLOCK_MONOTONIC, absolute-deadline sleeps) with two measurements around every sleep:
/// compute time = previous wake-up -> this SleepUntil() call (the whole loop body, physics included for --hal sim),
/// period error = wake-up - deadline (what cyclictest calls latency).
class MeasuringClock final : public hal::Clock {
 public:
  MeasuringClock(Histogram* period_error, Histogram* compute) noexcept : period_(period_error), compute_(compute) {}
  std::int64_t now_ns() const noexcept override { return mono_.now_ns(); }
  void SleepUntil(std::int64_t t_ns) noexcept override {
    const std::int64_t before = mono_.now_ns();
    if (last_wake_ns_ >= 0) compute_->Add(static_cast<double>(before - last_wake_ns_) * 1e-3);
    mono_.SleepUntil(t_ns);
    const std::int64_t woke = mono_.now_ns();
    period_->Add(static_cast<double>(woke - t_ns) * 1e-3);
    last_wake_ns_ = woke;
  }

 private:
  hal::MonotonicClock mono_;
  Histogram* period_;
  Histogram* compute_;
  std::int64_t last_wake_ns_ = -1;
};

/// Standing only: the MPC is never asked for a plan.
class NoMpcClient final : public locomotion::MpcClient {
 public:
  void Submit(const mpc::MpcInput&) noexcept override {}
  const core::MpcPlan& Latest(double) noexcept override { return plan_; }
  std::uint64_t solves() const noexcept override { return 0; }
  std::uint64_t failures() const noexcept override { return 0; }
  std::uint64_t deadline_misses() const noexcept override { return 0; }
  double last_solve_ms() const noexcept override { return 0.0; }
  int last_iterations() const noexcept override { return 0; }

 private:
  core::MpcPlan plan_{};
};

/// --hal sim: steps the ODE world by one control step after the command was written, inside the tick (so the
/// physics counts against the tick budget and its overruns, as it would for a plant model running in the loop).
class WorldStepper final : public TickObserver {
 public:
  explicit WorldStepper(sim::World& world) noexcept : world_(world) {}
  void OnTick(std::uint64_t, double, Mode, LogRecord*) noexcept override {
    // The plant is not the loop's code: its heap use is counted apart (and taken out of rt_heap_allocations).
    const std::uint64_t before = AllocCounter::Count();
    if (world_.Step() != core::Status::kOk) ++failed_steps_;
    allocations_ += AllocCounter::Count() - before;
  }
  int failed_steps() const noexcept { return failed_steps_; }
  std::uint64_t allocations() const noexcept { return allocations_; }

 private:
  sim::World& world_;
  int failed_steps_ = 0;
  std::uint64_t allocations_ = 0;
};

void Summary(JsonWriter& j, const char* key, const Histogram& h, std::size_t cap_us) {
  j.BeginObject(key)
      .Integer("count", static_cast<long long>(h.count()))
      .Number("min", h.min())
      .Number("mean", h.mean())
      .Number("p50", h.Percentile(50))
      .Number("p99", h.Percentile(99))
      .Number("p999", h.Percentile(99.9))
      .Number("max", h.max())
      .Integer("negative", static_cast<long long>(h.negatives()));
  j.BeginObject("histogram").Integer("bin_us", 1).Integer("max_us", static_cast<long long>(cap_us));
  j.BeginArray("counts");
  std::uint64_t above = h.overflow();
  for (std::size_t i = 0; i < kTrackedUs; ++i) {
    if (i < cap_us) {
      j.Integer(nullptr, static_cast<long long>(h.bin(i)));
    } else {
      above += h.bin(i);
    }
  }
  j.EndArray().Integer("overflow", static_cast<long long>(above)).EndObject();
  j.EndObject();
}

void LoopStatsJson(JsonWriter& j, const char* key, const TimingStats& s) {
  j.BeginObject(key)
      .Integer("count", static_cast<long long>(s.count()))
      .Number("p50", s.Percentile(50))
      .Number("p99", s.Percentile(99))
      .Number("p999", s.Percentile(99.9))
      .Number("max", s.max())
      .EndObject();
}

void PrintLine(const char* what, const Histogram& h, std::size_t cap_us) {
  std::uint64_t above = h.overflow();
  for (std::size_t i = cap_us; i < kTrackedUs; ++i) above += h.bin(i);
  std::printf("%-18s p50 %7.0f  p99 %7.0f  p99.9 %7.0f  max %8.1f  (min %.1f, mean %.1f; n %llu, > %zu us: %llu)\n",
              what, h.Percentile(50), h.Percentile(99), h.Percentile(99.9), h.max(), h.min(), h.mean(),
              static_cast<unsigned long long>(h.count()), cap_us, static_cast<unsigned long long>(above));
}

// What --require-rt refused, one phrase per missing privilege.
std::string Refused(const RtRequest& req, const RtGrant& g) {
  std::string r;
  auto add = [&r](const std::string& s) { r += (r.empty() ? "" : "; ") + s; };
  if (req.lock_memory && !g.memory_locked) add("mlockall(MCL_CURRENT|MCL_FUTURE) was refused");
  if (req.priority > 0 && !g.fifo) add("SCHED_FIFO priority " + std::to_string(req.priority) + " was refused");
  if (req.cpu >= 0 && !g.affinity) add("CPU affinity to cpu " + std::to_string(req.cpu) + " was refused");
  return r;
}

// "a\nb\n" -> "a; b" (RtGrant::errors is one line per refused privilege).
std::string OneLine(std::string s) {
  while (!s.empty() && s.back() == '\n') s.pop_back();
  std::string out;
  for (const char c : s) out += c == '\n' ? std::string("; ") : std::string(1, c);
  return out;
}

int Main(int argc, char** argv) {
  Cli cli("strider-jitter",
          "Runs the RT loop (standing controller) on the wall clock and reports period error (wake-up - deadline) "
          "and compute time: p50/p99/p99.9/max, 1 us histograms, overruns, and the RT privileges granted.");
  cli.AddDouble("--rate", 100.0, 4000.0, "loop rate [Hz]", 1000.0);
  cli.AddDouble("--duration", 0.1, 86400.0, "run time [s]", 10.0);
  cli.AddChoice("--hal", {"null", "sim"}, "null: fixed standing measurements; sim: the ODE world stepped in the tick",
                "null");
  cli.AddInt("--priority", 0, 99, "SCHED_FIFO priority of the loop thread (0: SCHED_OTHER)", 80);
  cli.AddInt("--cpu", -1, 1023, "pin the loop thread to this CPU (-1: no affinity)", -1);
  cli.AddSwitch("--require-rt", "refuse to run (exit 2) unless mlockall and SCHED_FIFO (and --cpu) are granted");
  cli.AddString("--json", "FILE", "write every figure (and both histograms) to FILE", "");
  cli.AddInt("--hist-max-us", 1, static_cast<std::int64_t>(kTrackedUs),
             "histogram range printed and written [us] (1 us bins; larger values count as overflow)", 2000);
  cli.AddSwitch("--no-histogram", "do not print the histogram (the JSON still has it)");
  cli.AddString("--log-dir", "DIR", "also run the log path: LogWorker thread writing the flight log (every tick) into DIR", "");
  cli.AddString("--config", "FILE", kConfigFlagHelp, "");
  cli.AddString("--model", "FILE", "robot model file (URDF)", DataDir() + "/robot/draco3.urdf");
  cli.AddSwitch("--quiet", "print only the summary lines");
  if (!cli.Parse(argc, argv, VersionText("strider-jitter"))) return 0;

  const double rate = cli.num("--rate");
  const double duration = cli.num("--duration");
  const bool use_sim = cli.str("--hal") == "sim";
  const auto cap_us = static_cast<std::size_t>(cli.integer("--hist-max-us"));
  RtRequest req;
  req.priority = static_cast<int>(cli.integer("--priority"));
  req.cpu = static_cast<int>(cli.integer("--cpu"));
  req.lock_memory = true;
  const bool require_rt = cli.on("--require-rt");
  if (require_rt && req.priority == 0)
    throw UsageError{"strider-jitter: --require-rt needs --priority in [1, 99] (got 0: SCHED_OTHER)"};
  if (req.cpu >= 0 && req.cpu >= static_cast<int>(sysconf(_SC_NPROCESSORS_CONF)))
    throw UsageError{"strider-jitter: --cpu " + std::to_string(req.cpu) + " is out of range [-1, " +
                     std::to_string(sysconf(_SC_NPROCESSORS_CONF) - 1) + "]"};

  // Init (may throw ConfigError -> exit 2, nothing started).
  RobotSetup setup = LoadRobotSetup(cli.str("--model"), cli.str("--config"));
  setup.params.rate_hz = rate;
  const core::RobotDescription& desc = setup.desc;
  const ControllerParams& params = setup.params;
  NoMpcClient mpc;
  StackOptions so;
  so.threaded_mpc = false;
  so.lockstep = false;
  so.duration_s = duration;
  so.initial_damping_s = 0.002;
  so.walk_after_stand = false;
  // On the heap: the stack (controller, planner, MPC workspaces) is ~1 MB, too much for a frame under ASan.
  const auto stack_owner = std::make_unique<ControllerStack>(setup, nullptr, so, &mpc);
  ControllerStack& stack = *stack_owner;

  auto period_error = std::make_unique<Histogram>();
  auto compute = std::make_unique<Histogram>();
  MeasuringClock clock(period_error.get(), compute.get());

  std::unique_ptr<sim::World> world;
  std::unique_ptr<sim::SimHal> sim_devices;
  std::unique_ptr<hal::NullHal> null_hal;
  std::unique_ptr<WorldStepper> stepper;
  std::optional<hal::Hal> loop_hal;
  if (use_sim) {
    sim::WorldConfig wc;
    wc.step_s = 1.0 / rate;
    world = std::make_unique<sim::World>(desc, wc);
    const core::ConfigVector q0 = locomotion::NominalStandingConfiguration(stack.controller().model(), params.posture);
    if (world->SetState(q0, core::VelocityVector::Zero()) != core::Status::kOk)
      throw core::ConfigError("simulation: cannot place the robot: " + std::string(world->last_error()));
    (void)world->Step();  // first step outside the loop: ODE sizes its arena here
    sim_devices = std::make_unique<sim::SimHal>(*world);
    (void)sim_devices->joints().Enable();
    stepper = std::make_unique<WorldStepper>(*world);
    loop_hal.emplace(hal::Hal{sim_devices->joints(), sim_devices->imu(), sim_devices->obstacles(), clock});
  } else {
    null_hal = std::make_unique<hal::NullHal>(desc, params.posture, clock);
    (void)null_hal->joints.Enable();
    loop_hal.emplace(null_hal->hal());
  }

  LogSink log;
  const bool logging = cli.given("--log-dir");
  if (logging) {
    LogOptions lo;
    lo.program = "strider-jitter";
    lo.run_dir = cli.str("--log-dir");
    lo.rate_hz = params.rate_hz;
    lo.log_rate_hz = 0.0;  // every tick: the log path at its full load
    lo.lockstep = false;
    log.Open(lo);
    log.StartWorker();
  }
  RtLoop loop(*loop_hal, stack.controller(), desc, stack.loop_config(), logging ? &log : nullptr, stepper.get());

  // Real-time set-up of this (the loop's) thread, checked.
  const RtGrant grant = SetUpRealtimeThread(req);
  if (require_rt && !grant.all_granted(req)) {
    if (logging) log.Stop();
    std::fprintf(stderr, "strider-jitter: --require-rt: refusing to run: %s (%s). Grant them (root or "
                         "CAP_SYS_NICE + CAP_IPC_LOCK, or ulimit -r 99 -l unlimited; containers: --ulimit "
                         "rtprio=99 --ulimit memlock=-1) or drop --require-rt.\n",
                 Refused(req, grant).c_str(), OneLine(grant.errors).c_str());
    return 2;
  }
  const bool quiet = cli.on("--quiet");
  if (!grant.all_granted(req))
    std::fprintf(stderr, "strider-jitter: warning: running without all RT privileges: %s (%s)\n",
                 Refused(req, grant).c_str(), OneLine(grant.errors).c_str());

  const int rc = loop.Run();

  // Back to SCHED_OTHER for the reporting.
  sched_param sp{};
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  if (logging) log.Stop();

  const LoopStats& st = loop.stats();
  const std::uint64_t world_allocations = stepper ? stepper->allocations() : 0;
  const std::uint64_t rt_allocations = st.rt_heap_allocations - world_allocations;
  const std::uint64_t ticks = st.tick_us.count();
  const double overrun_fraction = ticks > 0 ? static_cast<double>(st.overruns) / static_cast<double>(ticks) : 0.0;
  std::string faults;
  for (int id = 1; id < static_cast<int>(core::FaultId::kCount); ++id)
    if (loop.faults().has(static_cast<core::FaultId>(id)))
      faults += std::string(faults.empty() ? "" : ", ") + core::ToString(static_cast<core::FaultId>(id));

  utsname un{};
  (void)uname(&un);
  double load[3] = {0.0, 0.0, 0.0};
  const bool have_load = getloadavg(load, 3) == 3;

  std::printf("strider-jitter: %.0f Hz for %.1f s, hal %s: %llu ticks (%llu periods)\n", rate, duration,
              use_sim ? "sim" : "null", static_cast<unsigned long long>(ticks),
              static_cast<unsigned long long>(st.cycles));
  std::printf("privileges: %s\n", grant.Describe().c_str());
  PrintLine("period error [us]", *period_error, cap_us);
  PrintLine("compute [us]", *compute, cap_us);
  std::printf("overruns: %llu (%.4f of ticks; skipped periods %llu, max consecutive %d); rt_heap_allocations %llu; "
              "faults: %s; final mode %s\n",
              static_cast<unsigned long long>(st.overruns), overrun_fraction,
              static_cast<unsigned long long>(st.skipped_periods), st.max_consecutive_overruns,
              static_cast<unsigned long long>(rt_allocations), faults.empty() ? "none" : faults.c_str(),
              ToString(loop.mode()));
  if (stepper)
    std::printf("sim: %llu world allocation(s) in the physics steps (not the loop's), %d failed step(s)\n",
                static_cast<unsigned long long>(world_allocations), stepper->failed_steps());
  if (!quiet && !cli.on("--no-histogram")) {
    std::printf("# period error histogram, 1 us bins up to %zu us (empty bins omitted): us count\n", cap_us);
    for (std::size_t i = 0; i < cap_us; ++i)
      if (period_error->bin(i) > 0) std::printf("%06zu %06llu\n", i, static_cast<unsigned long long>(period_error->bin(i)));
  }

  if (cli.given("--json")) {
    JsonWriter j;
    j.BeginObject();
    j.String("tool", "strider-jitter");
    j.String("version", OneLine(VersionText("strider-jitter")));
    j.Number("rate_hz", rate);
    j.Number("period_us", 1e6 / rate);
    j.Number("duration_s", duration);
    j.String("hal", use_sim ? "sim" : "null");
    j.BeginObject("requested")
        .Integer("priority", req.priority)
        .Integer("cpu", req.cpu)
        .Bool("lock_memory", req.lock_memory)
        .Bool("require_rt", require_rt)
        .EndObject();
    j.BeginObject("privileges")
        .Bool("memory_locked", grant.memory_locked)
        .Bool("fifo", grant.fifo)
        .Integer("priority", grant.priority)
        .Bool("affinity", grant.affinity)
        .Integer("cpu", grant.cpu)
        .Bool("stack_prefaulted", grant.stack_prefaulted)
        .Bool("all_granted", grant.all_granted(req))
        .String("describe", grant.Describe())
        .String("errors", OneLine(grant.errors))
        .EndObject();
    j.Integer("ticks", static_cast<long long>(ticks));
    j.Integer("periods", static_cast<long long>(st.cycles));
    j.Integer("overruns", static_cast<long long>(st.overruns));
    j.Number("overrun_fraction", overrun_fraction);
    j.Integer("skipped_periods", static_cast<long long>(st.skipped_periods));
    j.Integer("max_consecutive_overruns", st.max_consecutive_overruns);
    j.Integer("rt_heap_allocations", static_cast<long long>(rt_allocations));  // the loop's code, physics excluded
    j.Bool("malloc_interposed", AllocCounter::MallocInterposed());
    Summary(j, "period_error_us", *period_error, cap_us);
    Summary(j, "compute_us", *compute, cap_us);
    j.BeginObject("loop_stats");
    LoopStatsJson(j, "tick_us", st.tick_us);
    LoopStatsJson(j, "wbc_us", st.wbc_us);
    LoopStatsJson(j, "period_error_us", st.period_error_us);
    j.EndObject();
    j.String("mode_final", ToString(loop.mode()));
    FaultsJson(j, loop.faults());
    if (stepper) {
      j.Integer("sim_failed_steps", stepper->failed_steps());
      j.Integer("sim_world_allocations", static_cast<long long>(world_allocations));
    }
    j.Integer("log_drops", static_cast<long long>(log.drops()));
    j.BeginObject("machine")
        .String("kernel", std::string(un.release) + " " + un.version)
        .Integer("cpus_online", sysconf(_SC_NPROCESSORS_ONLN));
    if (have_load) j.Numbers("load_average", {load[0], load[1], load[2]});
    j.EndObject();
    j.Integer("exit_code", rc);
    j.EndObject();
    std::ofstream out(cli.str("--json"));
    out << j.str() << "\n";
    if (!out) {
      std::fprintf(stderr, "strider-jitter: cannot write --json '%s'\n", cli.str("--json").c_str());
      return 1;
    }
  }
  if (rc != 0) {
    const core::FaultRecord& f = loop.faults().first();
    std::fprintf(stderr, "strider-jitter: fault %s at cycle %llu (index %d, value %g); loop put in damping\n",
                 core::ToString(f.id), static_cast<unsigned long long>(f.cycle), f.index, f.value);
  }
  return rc;
}

}  // namespace
}  // namespace strider::firmware

int main(int argc, char** argv) {
  return strider::firmware::RunMain("strider-jitter", strider::firmware::Main, argc, argv);
}
