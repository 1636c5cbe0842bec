// SPDX-License-Identifier: MIT
// Tool: runs the SRBD closed loop (10-step walk, optionally pushed) with the real-time solver options and prints the
// solve-time and iteration distributions (p50, p99, max), the outcomes, where the time goes, and a least-squares fit
// of the solve time on the deterministic work counters (the lockstep latency model's calibration data).
//   mpc_closed_loop_stats [--push] [--push-all] [--mix] [--deterministic] [--period S] [--latency S] [--timing]
//                         [--linear-forces] [--order N] [--max-iter N] [--tol X] [--repeat N] [--duration S]
//                         [--mallopt] [--csv FILE] [--ab ROUNDS] [--int|--num|--str IPOPT_OPTION VALUE]
// --ab: the run's inputs are also replayed by a solver with the previous options (test::UsePreviousSolverOptions) and
// one with the given options, alternately under the same load (CompareReplay).
#include <malloc.h>
#include <time.h>

#include <Eigen/QR>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>

#include "tests/control/mpc/mpc_test_support.hpp"
#include "tests/control/mpc/srbd_plant.hpp"

using namespace strider;
using namespace strider::mpc;

namespace {

// Least squares of the solve time t on work counters, and the residuals' distribution: what a lockstep latency model
// L = fit + margin (or fit x factor) has to cover. Model 1: t = b0 + b1 iterations. Model 2: t = b0 + b1
// factorizations + b2 backsolves + b3 function evaluations + b4 derivative evaluations.
void FitWork(const char* name, const std::vector<core::MpcSolveWork>& w, const std::vector<double>& t) {
  const auto n = static_cast<Eigen::Index>(t.size());
  if (n < 8) return;
  for (int model = 1; model <= 2; ++model) {
    Eigen::MatrixXd A(n, model == 1 ? 2 : 5);
    Eigen::VectorXd y(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const core::MpcSolveWork& c = w[static_cast<std::size_t>(i)];
      if (model == 1) {
        A.row(i) << 1.0, c.iterations;
      } else {
        A.row(i) << 1.0, c.factorizations, c.backsolves, c.function_evals, c.derivative_evals;
      }
      y[i] = t[static_cast<std::size_t>(i)];
    }
    const Eigen::VectorXd b = A.completeOrthogonalDecomposition().solve(y);
    const Eigen::VectorXd fit = A * b;
    std::vector<double> res, ratio;
    for (Eigen::Index i = 0; i < n; ++i) {
      res.push_back(y[i] - fit[i]);
      ratio.push_back(y[i] / std::max(1e-6, fit[i]));
    }
    if (model == 1) {
      std::printf("%s ~ %.3f + %.3f iterations\n", name, b[0], b[1]);
    } else {
      std::printf("%s ~ %.3f + %.3f factorizations + %.3f backsolves + %.3f f/g evals + %.3f derivative evals\n",
                  name, b[0], b[1], b[2], b[3], b[4]);
    }
    std::printf("  residual [ms]: p1 %.2f p50 %.2f p90 %.2f p99 %.2f max %.2f; measured/fit p50 %.2f p99 %.2f max %.2f\n",
                test::Percentile(res, 1), test::Percentile(res, 50), test::Percentile(res, 90),
                test::Percentile(res, 99), test::Percentile(res, 100), test::Percentile(ratio, 50),
                test::Percentile(ratio, 99), test::Percentile(ratio, 100));
  }
}

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Side by side under the same machine load: the recorded inputs are solved by two solvers, alternately (each one
// warm-started from its own previous solution, the order swapped every solve), `rounds` times over.
void CompareReplay(const std::vector<MpcInput>& in, const MpcConfig& cfg_a, const MpcConfig& cfg_b, int rounds) {
  struct Side {
    const char* name;
    MpcSolver solver;
    std::vector<double> wall, cpu, it;
    std::map<std::string, int> outcomes;
  };
  Side sides[2] = {{"before", {}, {}, {}, {}, {}}, {"after", {}, {}, {}, {}, {}}};
  if (sides[0].solver.Init(cfg_a) != core::Status::kOk || sides[1].solver.Init(cfg_b) != core::Status::kOk) return;
  core::MpcPlan plan;
  for (int r = 0; r < rounds; ++r) {
    for (Side& s : sides) {
      s.solver.Reset();
      (void)s.solver.Solve(in[0], &plan);  // cold start, not counted
    }
    for (std::size_t i = 1; i < in.size(); ++i) {
      for (int k = 0; k < 2; ++k) {
        Side& s = sides[(i + static_cast<std::size_t>(k)) % 2];
        const double c0 = ThreadCpuMs();
        (void)s.solver.Solve(in[i], &plan);
        s.cpu.push_back(ThreadCpuMs() - c0);
        s.wall.push_back(s.solver.stats().last_timing.total_ms);
        s.it.push_back(s.solver.stats().last_iterations);
        ++s.outcomes[core::ToString(s.solver.stats().last_outcome)];
      }
    }
  }
  std::printf("side by side, %d x %zu warm solves each:\n", rounds, in.size() - 1);
  for (Side& s : sides) {
    std::printf("  %-17s wall p50 %6.2f p99 %6.2f max %6.2f | CPU p50 %6.2f p99 %6.2f max %6.2f | iterations "
                "p50 %.0f p99 %.0f max %.0f |",
                s.name, test::Percentile(s.wall, 50), test::Percentile(s.wall, 99), test::Percentile(s.wall, 100),
                test::Percentile(s.cpu, 50), test::Percentile(s.cpu, 99), test::Percentile(s.cpu, 100),
                test::Percentile(s.it, 50), test::Percentile(s.it, 99), test::Percentile(s.it, 100));
    for (const auto& [k, n] : s.outcomes) std::printf(" %s:%d", k.c_str(), n);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool push = false, push_all = false, mix = false, deterministic = false, timing = false;
  int ab_rounds = 0;
  std::string csv;
  test::ClosedLoopOptions opt;
  opt.duration = 10.0;
  MpcConfig cfg;
  test::UsePlantReach(&cfg);
  int repeat = 1;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    auto next = [&] { return a + 1 < argc ? std::atof(argv[++a]) : 0.0; };
    if (s == "--push")
      push = true;
    else if (s == "--push-all")
      push_all = true;
    else if (s == "--mix")
      mix = true;
    else if (s == "--ab")
      ab_rounds = static_cast<int>(next());
    else if (s == "--csv" && a + 1 < argc)
      csv = argv[++a];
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
    else if (s == "--w-tilt")
      cfg.weights.tilt = next();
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
  if (push_all) opt.pushes = test::PushSet();
  std::vector<double> all_ms, all_cpu, all_it, eval, sym, fac, back, lin;
  std::map<int, int> iters;
  std::map<std::string, int> statuses, outcomes;
  std::vector<core::MpcSolveWork> works;
  std::ofstream out_csv;
  if (!csv.empty()) {
    out_csv.open(csv);
    out_csv << "run,solve,warm,status,outcome,iterations,factorizations,backsolves,function_evals,derivative_evals,"
               "free_variables,kkt_dimension,wall_ms,cpu_ms\n";
  }
  int kkt_min = 1 << 30, kkt_max = 0;
  bool fell = false;
  for (int rep = 0; rep < repeat; ++rep) {
    if (mix) {  // repetitions cycle through the unpushed walk, the paper's pushes and PushSet
      const std::vector<test::Push> sets[3] = {{}, {test::Push{0.25}, test::Push{0.85}}, test::PushSet()};
      opt.pushes = sets[rep % 3];
    }
    MpcSolver solver;
    if (solver.Init(cfg) != core::Status::kOk) return 1;
    const test::ClosedLoopResult r =
        test::RunClosedLoop(solver, plan, test::StandingState(plan, cfg), opt, false, ab_rounds > 0 && rep == 0);
    if (ab_rounds > 0 && rep == 0) {
      MpcConfig before = cfg;
      test::UsePreviousSolverOptions(&before);
      CompareReplay(r.inputs, before, cfg, ab_rounds);
    }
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
      ++outcomes[core::ToString(r.outcome[i])];
      const core::MpcSolveWork& w = r.work[i];
      works.push_back(w);
      if (out_csv.is_open()) {
        out_csv << rep << ',' << i << ',' << int{r.warm[i]} << ',' << core::ToString(r.status[i]) << ','
                << core::ToString(r.outcome[i]) << ',' << w.iterations << ',' << w.factorizations << ','
                << w.backsolves << ',' << w.function_evals << ',' << w.derivative_evals << ',' << w.free_variables
                << ',' << w.kkt_dimension << ',' << r.solve_ms[i] << ',' << r.cpu_ms[i] << '\n';
      }
      eval.push_back(r.timing[i].eval_ms);
      sym.push_back(r.timing[i].symbolic_ms);
      fac.push_back(r.timing[i].factor_ms);
      back.push_back(r.timing[i].backsolve_ms);
      kkt_min = std::min(kkt_min, r.kkt_dimension[i]);
      kkt_max = std::max(kkt_max, r.kkt_dimension[i]);
    }
    if (push || push_all) {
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
  FitWork("solve wall [ms]", works, all_ms);
  FitWork("solve thread CPU [ms]", works, all_cpu);
  std::printf("iterations histogram:");
  for (const auto& [k, n] : iters) std::printf(" %d:%d", k, n);
  std::printf("\nstatus:");
  for (const auto& [k, n] : statuses) std::printf(" %s:%d", k.c_str(), n);
  std::printf("\noutcome:");
  for (const auto& [k, n] : outcomes) std::printf(" %s:%d", k.c_str(), n);
  std::printf("\n");
  return fell ? 1 : 0;
}
