// SPDX-License-Identifier: MIT
// Tool: runs the SRBD closed loop (10-step walk, optionally the paper's two pushes) with the real-time solver options
// and prints the solve-time and iteration distributions (p50, p99, max) and where the time goes.
//   mpc_closed_loop_stats [--push] [--deterministic] [--period S] [--latency S] [--timing] [--linear-forces]
//                         [--order N] [--max-iter N] [--tol X] [--repeat N] [--duration S] [--mallopt]
//                         [--int|--num|--str IPOPT_OPTION VALUE]
#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

#include "tests/control/mpc/mpc_test_support.hpp"
#include "tests/control/mpc/srbd_plant.hpp"

using namespace strider;
using namespace strider::mpc;

int main(int argc, char** argv) {
  bool push = false, deterministic = false, timing = false;
  test::ClosedLoopOptions opt;
  opt.duration = 10.0;
  MpcConfig cfg;
  int repeat = 1;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    auto next = [&] { return a + 1 < argc ? std::atof(argv[++a]) : 0.0; };
    if (s == "--push")
      push = true;
    else if (s == "--deterministic")
      deterministic = true;
    else if (s == "--timing")
      timing = true;
    else if (s == "--linear-forces")
      opt.force_mode = ForceInterpolation::kLinear;
    else if (s == "--period")
      opt.replan_period = next();
    else if (s == "--latency")
      opt.latency = next();
    else if (s == "--order")
      cfg.solver.mumps_pivot_order = static_cast<int>(next());
    else if (s == "--max-iter")
      cfg.solver.max_iter_warm = static_cast<int>(next());
    else if (s == "--tol")
      cfg.solver.tol = next();
    else if (s == "--acc-tol")
      cfg.solver.acceptable_tol = next();
    else if (s == "--mu-init")
      cfg.solver.mu_init_warm = next();
    else if (s == "--repeat")
      repeat = static_cast<int>(next());
    else if (s == "--duration")
      opt.duration = next();
    else if (s == "--ray-reg")
      cfg.weights.ray_reg = next();
    else if (s == "--w-force")
      cfg.weights.force = next();
    else if (s == "--w-orient")
      cfg.weights.orientation = next();
    else if (s == "--w-comxy")
      cfg.weights.com_xy = next();
    else if (s == "--w-footxy")
      cfg.weights.foot_xy = next();
    else if (s == "--mallopt") {
      // What the firmware's RT set-up would do: keep freed heap memory (no trimming, no mmap for big blocks), so the
      // solver's per-solve allocations stop faulting fresh pages in.
      mallopt(M_MMAP_THRESHOLD, 256 << 20);
      mallopt(M_TRIM_THRESHOLD, 512 << 20);
      mallopt(M_TOP_PAD, 64 << 20);
    } else if (s == "--int" && a + 2 < argc) {
      cfg.solver.integer_options.emplace_back(argv[a + 1], std::atoi(argv[a + 2]));
      a += 2;
    } else if (s == "--num" && a + 2 < argc) {
      cfg.solver.numeric_options.emplace_back(argv[a + 1], std::atof(argv[a + 2]));
      a += 2;
    } else if (s == "--str" && a + 2 < argc) {
      cfg.solver.string_options.emplace_back(argv[a + 1], argv[a + 2]);
      a += 2;
    } else {
      std::fprintf(stderr, "unknown flag %s\n", s.c_str());
      return 2;
    }
  }
  if (deterministic) {
    cfg.solver.time_budget_s = cfg.solver.max_cpu_time_s = cfg.solver.late_after_s = 0.0;
  }
  if (timing) cfg.solver.print_timing_statistics = true;
  const core::ContactPlan plan = test::MakeWalkPlan(10);
  if (push) opt.pushes = {test::Push{0.25}, test::Push{0.85}};
  std::vector<double> all_ms, all_cpu, all_it, eval, sym, fac, back, lin;
  std::map<int, int> iters;
  std::map<std::string, int> statuses;
  int kkt_min = 1 << 30, kkt_max = 0;
  bool fell = false;
  for (int rep = 0; rep < repeat; ++rep) {
    MpcSolver solver;
    if (solver.Init(cfg) != core::Status::kOk) return 1;
    const test::ClosedLoopResult r = test::RunClosedLoop(solver, plan, test::StandingState(plan, cfg), opt);
    fell = fell || r.fell;
    std::printf("run %d: fell=%d t_end=%.3f final x=%.3f z=[%.3f, %.3f] max tilt %.3f rad, solves %zu, failures %llu\n",
                rep, r.fell, r.t_end, r.final_state.r.x(), r.min_com_z, r.max_com_z, r.max_tilt, r.solve_ms.size(),
                static_cast<unsigned long long>(solver.stats().failures));
    for (std::size_t i = 0; i < r.solve_ms.size(); ++i) {
      all_ms.push_back(r.solve_ms[i]);
      all_cpu.push_back(r.cpu_ms[i]);
      lin.push_back(r.timing[i].linear_total_ms);
      all_it.push_back(r.iterations[i]);
      ++iters[r.iterations[i]];
      ++statuses[core::ToString(r.status[i])];
      eval.push_back(r.timing[i].eval_ms);
      sym.push_back(r.timing[i].symbolic_ms);
      fac.push_back(r.timing[i].factor_ms);
      back.push_back(r.timing[i].backsolve_ms);
      kkt_min = std::min(kkt_min, r.kkt_dimension[i]);
      kkt_max = std::max(kkt_max, r.kkt_dimension[i]);
    }
    if (push) {
      for (const auto& pu : r.pushes) std::printf("  push at x=%.2f applied t=%.3f\n", pu.x_trigger, pu.t_applied);
      for (const auto& td : r.touchdowns) {
        const auto& c = plan.contact[static_cast<std::size_t>(td.contact)];
        std::printf("  touchdown contact %2d foot %d t=%.3f at (%.3f, %.3f) ref (%.3f, %.3f) dx=%+.3f dy=%+.3f\n",
                    td.contact, td.foot, td.t, td.p.x(), td.p.y(), c.p_WS.x(), c.p_WS.y(), td.p.x() - c.p_WS.x(),
                    td.p.y() - c.p_WS.y());
      }
    }
  }
  auto row = [](const char* name, const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    std::printf("%-22s mean %7.2f  p50 %7.2f  p90 %7.2f  p99 %7.2f  max %7.2f\n", name,
                v.empty() ? 0.0 : sum / static_cast<double>(v.size()), test::Percentile(v, 50), test::Percentile(v, 90),
                test::Percentile(v, 99), test::Percentile(v, 100));
  };
  std::printf("warm solves: %zu, KKT dimension %d..%d\n", all_ms.size(), kkt_min, kkt_max);
  row("solve wall [ms]", all_ms);
  row("solve thread CPU [ms]", all_cpu);
  row("linear system [ms]", lin);
  row("iterations", all_it);
  row("callbacks [ms]", eval);
  row("MUMPS symbolic [ms]", sym);
  row("MUMPS factor [ms]", fac);
  row("MUMPS backsolve [ms]", back);
  {
    // Least squares cpu = a + b * iterations: the per-solve fixed cost and the cost of one iteration.
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < all_cpu.size(); ++i) {
      n += 1;
      sx += all_it[i];
      sy += all_cpu[i];
      sxx += all_it[i] * all_it[i];
      sxy += all_it[i] * all_cpu[i];
    }
    const double b = (n * sxy - sx * sy) / std::max(1e-12, n * sxx - sx * sx);
    std::printf("thread CPU ~ %.2f ms per solve + %.2f ms per iteration (least squares)\n", (sy - b * sx) / n, b);
  }
  std::printf("iterations histogram:");
  for (const auto& [k, n] : iters) std::printf(" %d:%d", k, n);
  std::printf("\nstatus:");
  for (const auto& [k, n] : statuses) std::printf(" %s:%d", k.c_str(), n);
  std::printf("\n");
  return fell ? 1 : 0;
}
